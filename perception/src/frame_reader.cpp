// Reading one frame: a 16-bit depth PNG (geometry/png_io.h) or a PCD file (pcd_file.h).
#include "frame_reader.h"

#include <cmath>
#include <limits>
#include <sstream>

#include "geometry/errors.h"
#include "geometry/input_checks.h"
#include "pcd_file.h"
#include "perception/cloud_ops.h"
#include "perception/dataset.h"

namespace cellplan::perception {

namespace fs = std::filesystem;
using geometry::InputError;

std::string sizeText(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

PointCloud readDepthPngFrame(const fs::path& file, CameraIntrinsics camera, bool exact_size) {
  const geometry::Image<std::uint16_t> image = readDepthImage(file);
  if (exact_size) {
    if (image.width != camera.width || image.height != camera.height)
      throw InputError(file.string() + ": image is " + sizeText(image.width, image.height) + " but the camera is " +
                       sizeText(camera.width, camera.height));
  } else {
    // A lone PNG's intrinsics came without a size: the principal point must be near the centre.
    if (std::abs(camera.cx - (image.width - 1) / 2.0) > 0.1 * image.width ||
        std::abs(camera.cy - (image.height - 1) / 2.0) > 0.1 * image.height)
      throw InputError(file.string() + ": image is " + sizeText(image.width, image.height) +
                       " but the principal point (" + std::to_string(camera.cx) + ", " + std::to_string(camera.cy) +
                       ") is not near its centre: the intrinsics are for another size");
    camera.width = image.width;
    camera.height = image.height;
  }
  return requireDepth(depthToCloud(image.pixels, camera), file.string());
}

PointCloud readPcdFrame(const fs::path& file) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) throw InputError(file.string() + ": no such PCD file");
  PcdFile pcd = readPcdFile(file);
  PointCloud& cloud = pcd.cloud;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    Eigen::Vector3f& p = cloud.points[i];
    if (!p.allFinite()) {
      // NaN is how organised clouds mark "no reading"; an infinity is taken as the same.
      p.setConstant(std::numeric_limits<float>::quiet_NaN());
    } else if (p.cwiseAbs().maxCoeff() > geometry::kCellScale) {
      std::ostringstream s;
      s << file.string() << ": point " << i << " is at (" << p.x() << ", " << p.y() << ", " << p.z()
        << "), more than 100 m away: not metres, or a corrupt file";
      throw InputError(s.str());
    }
  }
  // The sensor's pose the file itself records (VIEWPOINT); identity in camera-frame clouds.
  if (!pcd.viewpoint.identity()) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = pcd.viewpoint.orientation.toRotationMatrix();
    T.translation() = pcd.viewpoint.origin;
    transformCloud(cloud, T);
  }
  return requireDepth(std::move(cloud), file.string());
}

PointCloud requireDepth(PointCloud cloud, const std::string& what) {
  if (cloud.validCount() == 0) throw InputError(what + ": the frame has no valid depth");
  return cloud;
}

}  // namespace cellplan::perception
