// A dataset's depth image, a 16-bit grey PNG (geometry/png_io.h) under perception's limits. A file
// of its own: a program that reads depth images and no clouds (the recorder) then links none of
// the cloud code, and so no PCL, which frame_reader.cpp's object would bring along.
#include <string>

#include "frame_limits.h"
#include "geometry/errors.h"
#include "geometry/file_io.h"
#include "geometry/png_io.h"
#include "perception/camera.h"
#include "perception/dataset.h"

namespace cellplan::perception {
namespace {

namespace fs = std::filesystem;
using geometry::InputError;

// A depth PNG's header: 1 to kMaxImageSide pixels a side, one channel of 16-bit grey. Run before
// any pixel is decoded (geometry::readGrey16Png's check), so a header claiming 1e6 x 1e6 pixels
// asks for nothing; the signature, corrupt and truncated data are the PNG reader's to refuse.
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

}  // namespace

geometry::Image<std::uint16_t> readDepthImage(const fs::path& file) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) throw InputError(file.string() + ": no such depth image");
  geometry::checkInputFile(file, kMaxFrameFileBytes);
  return geometry::readGrey16Png(file, [&](const geometry::PngFormat& format) { checkDepthPngFormat(file, format); });
}

}  // namespace cellplan::perception
