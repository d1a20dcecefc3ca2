#include "planning/stable_poses.h"

#include <algorithm>
#include <cmath>
#include <tuple>

#include "geometry/convex_hull.h"
#include "geometry/mesh_properties.h"

namespace cellplan::planning {

using geometry::Pose;

std::vector<StablePose> stablePoses(const ObjectModel& object, const StablePoseRequest& request) {
  const geometry::TriangleMesh& hull = object.hull;
  const Eigen::Vector3d& com = object.mass.center_of_mass;
  std::vector<StablePose> poses;
  for (const auto& facet : geometry::planarFacets(hull, 1e-4, 1e-6)) {
    StablePose pose;
    pose.face_normal = facet.normal;
    // Turn the face normal onto -z; the centre of mass's projection onto the face goes to the origin.
    Pose T = Pose::Identity();
    T.linear() = Eigen::Quaterniond::FromTwoVectors(facet.normal, -Eigen::Vector3d::UnitZ()).toRotationMatrix();
    // Yaw 0 means the object's x axis (its y axis when x points up or down) along the support's x,
    // so that an operator's yaw is the object's heading.
    Eigen::Vector3d heading = T.linear() * Eigen::Vector3d::UnitX();
    if (heading.head<2>().norm() < 0.1) heading = T.linear() * Eigen::Vector3d::UnitY();
    T.linear() = Eigen::AngleAxisd(-std::atan2(heading.y(), heading.x()), Eigen::Vector3d::UnitZ()) * T.linear();
    const Eigen::Vector3d projected = com - (facet.normal.dot(com) - facet.offset) * facet.normal;
    T.translation() = -(T.linear() * projected);
    pose.T_support_object = T;

    std::vector<Eigen::Vector2d> face_points, all_points;
    for (int t : facet.triangles) {
      for (int k = 0; k < 3; ++k) face_points.push_back((T * hull.vertices[hull.triangles[t][k]]).head<2>());
    }
    for (const auto& v : hull.vertices) all_points.push_back((T * v).head<2>());
    const geometry::Polygon2d face = geometry::convexHull2d(face_points);
    if (face.size() < 3 || !geometry::contains(face, Eigen::Vector2d::Zero())) continue;
    pose.margin = geometry::distanceToBoundary(face, Eigen::Vector2d::Zero());
    const double com_height = (T * com).z();
    pose.tip_angle = std::atan2(pose.margin, com_height);
    if (pose.margin < request.min_margin || pose.tip_angle < request.min_tip_angle) continue;
    pose.less_stable = pose.tip_angle < request.less_stable_below;
    pose.footprint = geometry::convexHull2d(all_points);
    poses.push_back(std::move(pose));
  }
  // Most stable first; ties (a cylinder's two end caps) broken by geometry, never by the order the
  // hull's faces happened to come in: the margin, then the face normal.
  const auto rounded = [](double x) { return std::llround(x * 1e6); };
  std::sort(poses.begin(), poses.end(), [&](const auto& a, const auto& b) {
    const auto ka = std::tuple{-rounded(a.tip_angle), -rounded(a.margin), rounded(a.face_normal.z()),
                               rounded(a.face_normal.y()), rounded(a.face_normal.x())};
    const auto kb = std::tuple{-rounded(b.tip_angle), -rounded(b.margin), rounded(b.face_normal.z()),
                               rounded(b.face_normal.y()), rounded(b.face_normal.x())};
    return ka < kb;
  });
  for (std::size_t i = 0; i < poses.size(); ++i) poses[i].id = static_cast<int>(i);
  return poses;
}

}  // namespace cellplan::planning
