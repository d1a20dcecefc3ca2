#pragma once
// Checks of a depth frame's file before its data are decoded: a header is not to be trusted (an
// empty PCD segfaulted PCL's reader; a PNG claiming 1e6 x 1e6 pixels asked OpenCV for a
// terabyte). Each throws InputError naming the file and the field.
#include <Eigen/Geometry>
#include <filesystem>

#include "geometry/png_io.h"

namespace cellplan::perception {

// The limits a frame file is held to.
constexpr std::size_t kMaxCloudPoints = 50'000'000;  // WIDTH x HEIGHT; a Kinect v2 frame is 217,088
constexpr std::uintmax_t kMaxFrameFileBytes = 2ull << 30;

// What a checked PCD header says that the reader needs besides PCL's answer.
struct PcdViewpoint {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  bool identity() const;
};

// A PCD file's header (VERSION, FIELDS, SIZE, TYPE, COUNT, WIDTH, HEIGHT, VIEWPOINT, POINTS, DATA)
// against itself and the file's length: sizes and types consistent, POINTS = WIDTH x HEIGHT within
// kMaxCloudPoints, x/y/z 32-bit floats, the data long enough (ascii: a line of the right number of
// values per point; binary: POINTS x the point's size; binary_compressed: its two sizes), a finite
// VIEWPOINT with a unit quaternion. Returns the viewpoint.
PcdViewpoint checkPcdFile(const std::filesystem::path& file);

// A depth PNG's header: 1 to kMaxImageSide pixels a side, one channel of 16-bit grey. Run before
// any pixel is decoded (geometry::readGrey16Png's check), so a header claiming 1e6 x 1e6 pixels
// asks for nothing; the signature, corrupt and truncated data are the PNG reader's to refuse.
void checkDepthPngFormat(const std::filesystem::path& file, const geometry::PngFormat& format);

}  // namespace cellplan::perception
