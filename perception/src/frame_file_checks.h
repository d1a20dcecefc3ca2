#pragma once
// Limits of a depth frame's file, and the checks of its header before its data are decoded: a
// header is not to be trusted (an empty PCD segfaulted PCL's reader; a PNG claiming 1e6 x 1e6
// pixels asked OpenCV for a terabyte). The PCD header's checks are pcd_file.h's. Each throws
// InputError naming the file and the field.
#include <cstdint>
#include <filesystem>

#include "geometry/png_io.h"

namespace cellplan::perception {

// The limits a frame file is held to.
constexpr std::size_t kMaxCloudPoints = 50'000'000;  // WIDTH x HEIGHT; a Kinect v2 frame is 217,088
constexpr std::uintmax_t kMaxFrameFileBytes = 2ull << 30;

// A depth PNG's header: 1 to kMaxImageSide pixels a side, one channel of 16-bit grey. Run before
// any pixel is decoded (geometry::readGrey16Png's check), so a header claiming 1e6 x 1e6 pixels
// asks for nothing; the signature, corrupt and truncated data are the PNG reader's to refuse.
void checkDepthPngFormat(const std::filesystem::path& file, const geometry::PngFormat& format);

}  // namespace cellplan::perception
