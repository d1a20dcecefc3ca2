#pragma once
// Casts the rays of a pinhole camera into a set of triangle surfaces placed in the world frame.
// Built once per cell (a bounding-volume tree over every triangle), then rendered from any pose.

#include <memory>
#include <string>
#include <vector>

#include "geometry/pose.h"
#include "geometry/robot_model.h"
#include "geometry/shape.h"
#include "recorder/camera.h"
#include "recorder/images.h"

namespace cellplan::recorder {

struct Surface {
  std::string id;
  geometry::TriangleMesh mesh;  // world frame
};

// The mesh with its vertices mapped by T (e.g. an object's mesh by T_world_object).
geometry::TriangleMesh transformed(const geometry::TriangleMesh& mesh, const geometry::Pose& T);

// One surface per link of the robot that has collision shapes (id: the link's name), its shapes
// triangulated and placed by forward kinematics at q, the robot's root at the world's origin.
std::vector<Surface> robotSurfaces(const geometry::RobotModel& robot, const Eigen::VectorXd& q);

class RayCaster {
 public:
  explicit RayCaster(const std::vector<Surface>& surfaces);  // throws InputError when there is no triangle
  ~RayCaster();
  RayCaster(RayCaster&&) noexcept;
  RayCaster& operator=(RayCaster&&) noexcept;

  // The nearest surface through every pixel centre; TrueView::surface indexes the constructor's list.
  TrueView render(const CameraIntrinsics& camera, const geometry::Pose& T_world_camera) const;

 private:
  struct Tree;
  std::unique_ptr<Tree> tree_;
};

}  // namespace cellplan::recorder
