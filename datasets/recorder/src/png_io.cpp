#include "recorder/png_io.h"

#include <cmath>
#include <cstdint>

#include "geometry/errors.h"
#include "geometry/png_io.h"
#include "perception/dataset.h"

namespace cellplan::recorder {

void writeDepthPng(const std::filesystem::path& file, const DepthImage& depth) {
  geometry::Image<std::uint16_t> units(depth.width, depth.height);
  for (std::size_t i = 0; i < depth.pixels.size(); ++i) {
    const double unit = std::round(depth.pixels[i] * kDepthUnitsPerMetre);
    if (!(unit >= 0.0 && unit <= 65535.0)) {
      throw geometry::InputError(file.string() + ": depth " + std::to_string(depth.pixels[i]) +
                                 " m does not fit a 16-bit PNG at 5000 units per metre");
    }
    units.pixels[i] = static_cast<std::uint16_t>(unit);
  }
  geometry::writePng(file, units, geometry::PngCompression::Smallest);
}

void writeColourPng(const std::filesystem::path& file, const ColourImage& colour) {
  geometry::writePng(file, colour, geometry::PngCompression::Smallest);
}

DepthImage readDepthPng(const std::filesystem::path& file) {
  const geometry::Image<std::uint16_t> units = perception::readDepthImage(file);
  DepthImage depth(units.width, units.height);
  for (std::size_t i = 0; i < units.pixels.size(); ++i) depth.pixels[i] = units.pixels[i] / kDepthUnitsPerMetre;
  return depth;
}

}  // namespace cellplan::recorder
