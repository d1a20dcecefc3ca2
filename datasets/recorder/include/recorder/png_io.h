#pragma once
// PNG files of a dataset: depth as 16-bit single-channel in fixed units per metre (the TUM RGB-D
// convention, 0 = no reading), colour as 8-bit RGB.

#include <filesystem>

#include "recorder/images.h"

namespace cellplan::recorder {

constexpr double kDepthUnitsPerMetre = 5000.0;

// Through geometry/png_io.h at its smallest (the recordings are committed). Depths are rounded to
// the nearest unit. Throws InputError when the file cannot be written or a depth does not fit 16 bits.
void writeDepthPng(const std::filesystem::path& file, const DepthImage& depth);
void writeColourPng(const std::filesystem::path& file, const ColourImage& colour);
// As perception reads a dataset's depth image (perception::readDepthImage): throws InputError
// naming the file when it is unreadable or not a 16-bit single-channel image.
DepthImage readDepthPng(const std::filesystem::path& file);

}  // namespace cellplan::recorder
