#pragma once
// Our cloud to PCL's and back (private to perception: PCL types never leave src/).
#include <pcl/console/print.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include "perception/point_cloud.h"

namespace cellplan::perception {

// Keeps organisation and NaN points (PCL marks such clouds not dense).
// PCL only ever runs on clouds converted here, so this is where its console is silenced, once:
// its messages ("Sample points too similar..." from RANSAC and the like) are diagnostics of its
// own whose outcome our code handles and reports, and they would break the user's progress lines.
inline pcl::PointCloud<pcl::PointXYZ>::Ptr toPcl(const PointCloud& cloud) {
  static const bool silenced = (pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS), true);
  (void)silenced;
  auto out = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  out->resize(cloud.size());
  bool dense = true;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3f& p = cloud.points[i];
    (*out)[i].getVector3fMap() = p;
    dense = dense && p.allFinite();
  }
  out->width = static_cast<std::uint32_t>(cloud.organised() ? cloud.width : cloud.size());
  out->height = static_cast<std::uint32_t>(cloud.organised() ? cloud.height : 1);
  out->is_dense = dense;
  return out;
}

}  // namespace cellplan::perception
