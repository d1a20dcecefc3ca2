#pragma once
// Where the object can be put down: stable poses at positions inside a support surface's polygon,
// at several yaws, clear of the rest of the cell.

#include <Eigen/Core>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "geometry/collision_world.h"
#include "geometry/scene.h"
#include "planning/stable_poses.h"

namespace cellplan::planning {

struct Placement {
  int id = 0;
  std::string surface;
  int stable_pose = 0;
  double yaw = 0.0;  // rad: the object's heading on the surface
  geometry::Pose T_world_object;
};

struct PlacementRequest {
  double spacing = 0.05;       // m between positions on a surface
  int yaw_samples = 8;         // over a full turn
  double edge_margin = 0.005;  // m the footprint keeps from the polygon's edges
  double clearance = 0.002;    // m the object keeps from obstacles (walls, other objects)
};

// What an operator gives: a point on a surface, optionally the heading and which face is down.
struct PlacementTarget {
  std::string surface;
  Eigen::Vector2d point;                     // world x, y; z follows from the surface
  std::optional<double> yaw;                 // rad; every sampled yaw when absent
  std::optional<Eigen::Vector3d> face_down;  // object-frame direction that points down (e.g. +z: upside down)
  double face_tolerance = 0.35;              // rad between face_down and a stable pose's face normal

  // Whether the object resting in `pose` has this target's face down (any pose when none is asked for).
  bool wantsFaceOf(const StablePose& pose) const;
};

// The faces as an operator names them: the object-frame axis that points down.
struct NamedFace {
  const char* name;  // +x -x +y -y +z -z
  Eigen::Vector3d down;
};
const std::vector<NamedFace>& namedFaces();

class PlacementPlanner {
 public:
  // world: the scene's obstacles as environment (the robot in it is ignored here).
  PlacementPlanner(const ObjectModel& object, std::vector<StablePose> stable_poses, const geometry::Scene& scene,
                   const geometry::CollisionWorld& world);

  const std::vector<StablePose>& stablePoses() const { return stable_poses_; }
  std::vector<Placement> onSurface(const geometry::SupportSurface& surface, const PlacementRequest& request = {}) const;
  // Intermediate placements for re-grasping: every surface of the scene.
  std::vector<Placement> everywhere(const PlacementRequest& request = {}) const;
  // One placement drawn at random: a surface (by area), a point on it, a stable pose and a yaw;
  // nullopt when the draw does not fit there.
  std::optional<Placement> sample(std::mt19937_64& rng, const PlacementRequest& request = {}) const;
  // The candidates that satisfy the target; empty when none fits there (see whyNot).
  std::vector<Placement> forTarget(const PlacementTarget& target, const PlacementRequest& request = {}) const;
  // Why a target has no candidate, in words.
  std::string whyNot(const PlacementTarget& target, const PlacementRequest& request = {}) const;

 private:
  enum class Fit { kFits, kOffSurface, kCollides };
  Fit tryPlacement(const geometry::SupportSurface& surface, const geometry::Polygon2d& polygon, const StablePose& pose,
                   const Eigen::Vector3d& point, double yaw, const PlacementRequest& request,
                   geometry::Pose& T_world_object) const;
  std::vector<const StablePose*> posesWithFaceDown(const PlacementTarget& target) const;

  const ObjectModel& object_;
  std::vector<StablePose> stable_poses_;
  const geometry::Scene& scene_;
  const geometry::CollisionWorld& world_;
  geometry::CollisionGeometry hull_;
};

// Parses "surface=table,x=0.4,y=0.1[,yaw=90][,down=+z]" (yaw in degrees; down one of
// +x -x +y -y +z -z, in the object frame). Throws InputError naming the bad field.
PlacementTarget parsePlacementTarget(const std::string& spec);

}  // namespace cellplan::planning
