#include "frame_file_checks.h"

#include <string>

#include "geometry/errors.h"
#include "perception/camera.h"

namespace cellplan::perception {

namespace fs = std::filesystem;
using geometry::InputError;

void checkDepthPngFormat(const fs::path& file, const geometry::PngFormat& format) {
  const std::string where = file.string();
  const auto max_side = static_cast<std::uint32_t>(kMaxImageSide);
  if (format.width < 1 || format.height < 1 || format.width > max_side || format.height > max_side)
    throw InputError(where + ": " + std::to_string(format.width) + "x" + std::to_string(format.height) +
                     " pixels; a depth image has 1 to " + std::to_string(kMaxImageSide) + " a side");
  if (format.colour_type != 0)
    throw InputError(where + ": PNG colour type " + std::to_string(format.colour_type) +
                     "; a depth image is one channel of grey (colour type 0)");
  if (format.bit_depth != 16)
    throw InputError(where + ": " + std::to_string(format.bit_depth) +
                     "-bit depth; expected 16-bit unsigned depth (e.g. 5000 units per metre)");
}

}  // namespace cellplan::perception
