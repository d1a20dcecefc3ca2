#pragma once
// The limits a depth frame's file is held to, checked against its header before its data are
// decoded: a header is not to be trusted (an empty PCD segfaulted PCL's reader; a PNG claiming
// 1e6 x 1e6 pixels asked OpenCV for a terabyte). The checks are pcd_file.h's and depth_image.cpp's.
#include <cstddef>
#include <cstdint>

namespace cellplan::perception {

constexpr std::size_t kMaxCloudPoints = 50'000'000;  // WIDTH x HEIGHT; a Kinect v2 frame is 217,088
constexpr std::uintmax_t kMaxFrameFileBytes = 2ull << 30;

}  // namespace cellplan::perception
