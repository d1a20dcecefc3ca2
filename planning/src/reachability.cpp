#include "planning/reachability.h"

#include <cmath>
#include <numbers>

#include "geometry/arm_ik.h"

namespace cellplan::planning {

using geometry::Pose;

geometry::EnvironmentObject tableObject(const TableTop& table) {
  const Eigen::Vector3d size(table.x_range[1] - table.x_range[0], table.y_range[1] - table.y_range[0], table.thickness);
  Pose T = Pose::Identity();
  T.translation() = Eigen::Vector3d(0.5 * (table.x_range[0] + table.x_range[1]),
                                    0.5 * (table.y_range[0] + table.y_range[1]), table.height - 0.5 * table.thickness);
  return {"table", {geometry::PlacedShape{geometry::Box{size}, T}}};
}

double ReachabilityMap::fraction(std::size_t arm) const {
  std::size_t n = 0;
  for (bool r : reachable[arm]) n += r;
  return reachable[arm].empty() ? 0.0 : double(n) / double(reachable[arm].size());
}

double ReachabilityMap::fractionAll() const {
  if (reachable.empty() || reachable.front().empty()) return 0.0;
  std::size_t n = 0;
  for (std::size_t c = 0; c < reachable.front().size(); ++c) {
    bool all = true;
    for (const auto& arm : reachable) all = all && arm[c];
    n += all;
  }
  return double(n) / double(reachable.front().size());
}

namespace {

std::vector<double> cellCentres(const Eigen::Vector2d& range, double step) {
  std::vector<double> centres;
  for (double v = range[0] + 0.5 * step; v < range[1]; v += step) centres.push_back(v);
  return centres;
}

}  // namespace

Pose topDownGrasp(const Eigen::Vector3d& p, double yaw) {
  const Eigen::Vector3d z(0, 0, -1);
  const Eigen::Vector3d y(std::cos(yaw), std::sin(yaw), 0);
  Pose T = Pose::Identity();
  T.linear() << y.cross(z), y, z;
  T.translation() = p;
  return T;
}

ReachabilityMap computeReachability(const geometry::CollisionWorld& world, const TableTop& table,
                                    const Eigen::VectorXd& seed, const ReachabilityRequest& request) {
  const geometry::RobotModel& robot = world.robot();
  ReachabilityMap map;
  map.xs = cellCentres(table.x_range, request.step);
  map.ys = cellCentres(table.y_range, request.step);
  if (request.arms.empty()) {
    for (const auto& a : robot.arms()) map.arms.push_back(a.name);
  } else {
    map.arms = request.arms;
  }
  geometry::CollisionData data(world);
  geometry::IkRequest ik_request;
  ik_request.seed = seed;
  for (const auto& arm_name : map.arms) {
    const geometry::ArmIkSolver solver(robot, arm_name);
    std::vector<bool> reachable(map.xs.size() * map.ys.size(), false);
    for (std::size_t ix = 0; ix < map.xs.size(); ++ix) {
      for (std::size_t iy = 0; iy < map.ys.size(); ++iy) {
        const Eigen::Vector3d p(map.xs[ix], map.ys[iy], table.height + request.grasp_height);
        bool found = false;
        for (int k = 0; k < request.yaw_samples && !found; ++k) {
          const double yaw = std::numbers::pi * k / request.yaw_samples;
          ++map.ik_calls;
          for (const auto& q : solver.solve(topDownGrasp(p, yaw), ik_request).solutions) {
            ++map.collision_checks;
            if (!geometry::checkCollision(world, data, q).collision) {
              found = true;
              break;
            }
          }
        }
        reachable[ix * map.ys.size() + iy] = found;
      }
    }
    map.reachable.push_back(std::move(reachable));
  }
  return map;
}

}  // namespace cellplan::planning
