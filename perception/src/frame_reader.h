#pragma once
// Reading one frame of a file per frame, for the dataset readers (dataset_reader.h): what
// readFrame in dataset.h refuses is refused here.
#include <filesystem>
#include <string>

#include "perception/camera.h"
#include "perception/point_cloud.h"

namespace cellplan::perception {

// A 16-bit depth PNG through `camera`: of its size when `exact_size`, else of the image's size
// with the principal point near its centre (a lone PNG's intrinsics come without a size).
PointCloud readDepthPngFrame(const std::filesystem::path& file, CameraIntrinsics camera, bool exact_size);
// A PCD file, moved by the VIEWPOINT it records.
PointCloud readPcdFrame(const std::filesystem::path& file);
// The cloud, or InputError naming `what` when it has no valid depth.
PointCloud requireDepth(PointCloud cloud, const std::string& what);
// "640x480".
std::string sizeText(int width, int height);

}  // namespace cellplan::perception
