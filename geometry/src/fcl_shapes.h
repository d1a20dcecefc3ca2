#pragma once
// Our shapes to FCL's. Private to the geometry module.

#include <fcl/fcl.h>

#include <memory>
#include <vector>

#include "geometry/collision_world.h"
#include "geometry/shape.h"

namespace cellplan::geometry {

std::shared_ptr<fcl::CollisionGeometryd> toFcl(const ShapeGeometry& shape);

inline fcl::Transform3d toFcl(const Pose& T) {
  fcl::Transform3d out = fcl::Transform3d::Identity();
  out.linear() = T.linear();
  out.translation() = T.translation();
  return out;
}

struct FclShape {
  std::shared_ptr<fcl::CollisionGeometryd> geometry;
  Pose T_owner_shape;
  // A sphere around it in the owner's frame: how far it reaches from the owner's origin.
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double radius = 0.0;
};
// The FCL shape of one of ours, with its bounding sphere.
FclShape toFclShape(const PlacedShape& shape);

struct CollisionGeometry::Impl {
  std::vector<FclShape> shapes;
};

}  // namespace cellplan::geometry
