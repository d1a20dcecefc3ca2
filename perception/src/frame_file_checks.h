#pragma once
// Checks of a depth frame's file before PCL or OpenCV reads it: both trust the header they are
// given (an empty PCD segfaulted PCL's reader; a PNG claiming 1e6 x 1e6 pixels asked OpenCV for a
// terabyte). Each throws InputError naming the file and the field.
#include <Eigen/Geometry>
#include <filesystem>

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

// A PNG's signature, its IHDR (1 to kMaxImageSide pixels a side, 16-bit greyscale: a depth image)
// and its chunks up to IEND within the file (a truncated file is refused).
void checkDepthPngFile(const std::filesystem::path& file);

}  // namespace cellplan::perception
