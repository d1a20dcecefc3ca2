#pragma once
// Where each arm can grasp over a table: a grid over the table top, and for each cell whether a
// top-down grasp (approach straight down, any of several yaws) has a collision-free IK solution.

#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "geometry/collision_world.h"

namespace cellplan::planning {

struct TableTop {
  double height = -0.22;                // z of the top in the WAIST frame
  Eigen::Vector2d x_range{0.15, 0.75};  // m, forward
  Eigen::Vector2d y_range{-0.6, 0.6};   // m, left positive
  double thickness = 0.04;
};

// TCP pose of a top-down grasp at p: approach (z) straight down, closing axis (y) at yaw.
geometry::Pose topDownGrasp(const Eigen::Vector3d& p, double yaw);

// The table as an environment object (a slab below the top).
geometry::EnvironmentObject tableObject(const TableTop& table);

struct ReachabilityRequest {
  double step = 0.05;             // m between grid cells
  double grasp_height = 0.05;     // m of the TCP above the table top
  int yaw_samples = 8;            // grasp yaws tried over [0, pi)
  std::vector<std::string> arms;  // empty: every arm of the robot
};

struct ReachabilityMap {
  std::vector<double> xs, ys;  // cell centres
  std::vector<std::string> arms;
  // reachable[arm][ix * ys.size() + iy]
  std::vector<std::vector<bool>> reachable;
  bool at(std::size_t arm, std::size_t ix, std::size_t iy) const { return reachable[arm][ix * ys.size() + iy]; }
  double fraction(std::size_t arm) const;
  double fractionAll() const;  // cells every arm reaches
  int ik_calls = 0;
  int collision_checks = 0;
};

// world: the robot with the table (and whatever else) as environment. seed: configuration the
// other joints take (e.g. the initial pose).
ReachabilityMap computeReachability(const geometry::CollisionWorld& world, const TableTop& table,
                                    const Eigen::VectorXd& seed, const ReachabilityRequest& request = {});

}  // namespace cellplan::planning
