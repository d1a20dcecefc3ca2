#pragma once
// PCL's PCD reader as the reference for ours (perception/src/pcd_file.h): what perception took from
// pcl::PCDReader until issue 15 (x, y, z and the label field's first value, up to 4 of its bytes,
// from the PCLPointCloud2), and the comparison with what readPcdFile reads.
#include <pcl/PCLPointCloud2.h>
#include <pcl/io/pcd_io.h>

#include <cmath>
#include <cstring>
#include <optional>
#include <string>

#include "pcd_file.h"

namespace cellplan::test {

struct PclPcd {
  perception::PointCloud cloud;
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
};

// nullopt when PCL refuses the file.
inline std::optional<PclPcd> readWithPcl(const std::filesystem::path& file) {
  pcl::PCLPointCloud2 raw;
  PclPcd read;
  int version = 0;
  if (pcl::PCDReader().read(file.string(), raw, read.origin, read.orientation, version) < 0) return std::nullopt;
  const auto field = [&](const char* name) -> const pcl::PCLPointField* {
    for (const auto& f : raw.fields)
      if (f.name == name) return &f;
    return nullptr;
  };
  const pcl::PCLPointField *x = field("x"), *y = field("y"), *z = field("z"), *label = field("label");
  const std::size_t n = std::size_t{raw.width} * raw.height;
  if (!x || !y || !z || raw.data.size() < n * raw.point_step) return std::nullopt;
  perception::PointCloud& cloud = read.cloud;
  cloud.width = static_cast<int>(raw.width);
  cloud.height = static_cast<int>(raw.height);
  cloud.points.resize(n);
  if (label) cloud.labels.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t* p = raw.data.data() + i * raw.point_step;
    std::memcpy(&cloud.points[i].x(), p + x->offset, 4);
    std::memcpy(&cloud.points[i].y(), p + y->offset, 4);
    std::memcpy(&cloud.points[i].z(), p + z->offset, 4);
    if (label)
      std::memcpy(&cloud.labels[i], p + label->offset, std::min<std::size_t>(4, pcl::getFieldSize(label->datatype)));
  }
  return read;
}

// How `ours` differs from what PCL read: organisation, x, y, z to the bit (NaN for NaN), labels,
// the viewpoint (PCL keeps floats and an unnormalised quaternion: 1e-6); "" when in nothing.
inline std::string differenceFromPcl(const perception::PcdFile& ours, const PclPcd& pcl) {
  const perception::PointCloud &a = ours.cloud, &b = pcl.cloud;
  if (a.width != b.width || a.height != b.height || a.size() != b.size())
    return std::to_string(a.width) + "x" + std::to_string(a.height) + " points here, " + std::to_string(b.width) + "x" +
           std::to_string(b.height) + " by PCL";
  if (a.labels.size() != b.labels.size()) return "labels here and not by PCL, or the other way round";
  for (std::size_t i = 0; i < a.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      const float p = a.points[i][k], q = b.points[i][k];
      if (std::memcmp(&p, &q, 4) != 0 && !(std::isnan(p) && std::isnan(q)))
        return "point " + std::to_string(i) + " coordinate " + std::to_string(k) + ": " + std::to_string(p) +
               " here, " + std::to_string(q) + " by PCL";
    }
    if (!a.labels.empty() && a.labels[i] != b.labels[i])
      return "point " + std::to_string(i) + ": label " + std::to_string(a.labels[i]) + " here, " +
             std::to_string(b.labels[i]) + " by PCL";
  }
  if ((ours.viewpoint.origin - pcl.origin.head<3>().cast<double>()).norm() > 1e-6 ||
      ours.viewpoint.orientation.angularDistance(pcl.orientation.normalized().cast<double>()) > 1e-6)
    return "another viewpoint";
  return "";
}

}  // namespace cellplan::test
