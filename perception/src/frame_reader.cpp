// Reading one frame: a 16-bit depth PNG (geometry/png_io.h), a PCD through PCL.
#include <pcl/PCLPointCloud2.h>
#include <pcl/io/pcd_io.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>

#include "frame_file_checks.h"
#include "geometry/errors.h"
#include "geometry/file_io.h"
#include "geometry/input_checks.h"
#include "perception/cloud_ops.h"
#include "perception/dataset.h"

namespace cellplan::perception {
namespace {

namespace fs = std::filesystem;
using geometry::InputError;

std::string sizeText(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

PointCloud readDepthPng(const fs::path& file, CameraIntrinsics camera, bool exact_size) {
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
  return depthToCloud(image.pixels, camera);
}

int fieldIndex(const pcl::PCLPointCloud2& cloud, const std::string& name) {
  for (std::size_t i = 0; i < cloud.fields.size(); ++i)
    if (cloud.fields[i].name == name) return static_cast<int>(i);
  return -1;
}

PointCloud readPcd(const fs::path& file) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) throw InputError(file.string() + ": no such PCD file");
  const PcdViewpoint viewpoint = checkPcdFile(file);
  pcl::PCLPointCloud2 raw;
  pcl::PCDReader reader;
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
  int version = 0;
  if (reader.read(file.string(), raw, origin, orientation, version) < 0)
    throw InputError(file.string() + ": not a readable PCD file (corrupt header or data)");
  const int ix = fieldIndex(raw, "x"), iy = fieldIndex(raw, "y"), iz = fieldIndex(raw, "z");
  // checkPcdFile saw them; PCL must have read what it was given.
  if (ix < 0 || iy < 0 || iz < 0 || raw.data.size() < std::size_t{raw.width} * raw.height * raw.point_step)
    throw InputError(file.string() + ": not a readable PCD file (corrupt header or data)");
  const int il = fieldIndex(raw, "label");

  PointCloud cloud;
  const std::size_t n = static_cast<std::size_t>(raw.width) * raw.height;
  cloud.points.resize(n);
  cloud.width = static_cast<int>(raw.width);
  cloud.height = static_cast<int>(raw.height);
  if (il >= 0) cloud.labels.resize(n);
  const std::uint8_t* data = raw.data.data();
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t* p = data + i * raw.point_step;
    float xyz[3];
    std::memcpy(&xyz[0], p + raw.fields[ix].offset, 4);
    std::memcpy(&xyz[1], p + raw.fields[iy].offset, 4);
    std::memcpy(&xyz[2], p + raw.fields[iz].offset, 4);
    cloud.points[i] = Eigen::Vector3f(xyz[0], xyz[1], xyz[2]);
    if (!cloud.points[i].allFinite()) {
      // NaN is how organised clouds mark "no reading"; an infinity is taken as the same.
      cloud.points[i].setConstant(std::numeric_limits<float>::quiet_NaN());
    } else if (cloud.points[i].cwiseAbs().maxCoeff() > geometry::kCellScale) {
      std::ostringstream s;
      s << file.string() << ": point " << i << " is at (" << xyz[0] << ", " << xyz[1] << ", " << xyz[2]
        << "), more than 100 m away: not metres, or a corrupt file";
      throw InputError(s.str());
    }
    if (il >= 0) {
      std::uint32_t label = 0;
      std::memcpy(&label, p + raw.fields[il].offset, std::min<std::size_t>(4, pcl::getFieldSize(raw.fields[il].datatype)));
      cloud.labels[i] = label;
    }
  }
  // The sensor's pose the file itself records (VIEWPOINT); identity in camera-frame clouds.
  // Taken from the checked header rather than PCL's copy, which keeps a NaN as it is.
  if (!viewpoint.identity()) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = viewpoint.orientation.toRotationMatrix();
    T.translation() = viewpoint.origin;
    transformCloud(cloud, T);
  }
  return cloud;
}

}  // namespace

geometry::Image<std::uint16_t> readDepthImage(const fs::path& file) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) throw InputError(file.string() + ": no such depth image");
  geometry::checkInputFile(file, kMaxFrameFileBytes);
  return geometry::readGrey16Png(file, [&](const geometry::PngFormat& format) { checkDepthPngFormat(file, format); });
}

PointCloud readFrame(const Dataset& dataset, std::size_t index) {
  const DepthFrame& frame = dataset.frames.at(index);
  PointCloud cloud;
  if (frame.file.extension() == ".pcd" || frame.file.extension() == ".PCD") {
    cloud = readPcd(frame.file);
  } else {
    if (!dataset.camera) throw InputError(frame.file.string() + ": no camera intrinsics for a depth image");
    cloud = readDepthPng(frame.file, dataset.camera->intrinsics, dataset.layout == DatasetLayout::Tum || dataset.camera->intrinsics.width > 0);
  }
  if (cloud.validCount() == 0) throw InputError(frame.file.string() + ": the frame has no valid depth");
  return cloud;
}

}  // namespace cellplan::perception
