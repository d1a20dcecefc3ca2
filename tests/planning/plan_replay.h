#pragma once
// An independent replay of a plan at a finer resolution than the planner's, for the planning tests.

#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <string>

#include "geometry/kinematics.h"
#include "planning/grasp_reachability.h"
#include "planning/task_planner.h"

namespace cellplan::planning {

// Replays a plan as the robot would do it, tracking the object: resting where it is until a
// hand closes on it (grasp), held by that hand until it opens (release; in a hand-over the other
// hand has closed first, and takes it). Every configuration on every path, and every 0.005 rad
// between, must be within the joint limits and free of collision: robot with itself and the
// cell, the object with the robot (but the hand holding it) and, once more than the lift height
// from where it was taken or put, with the cell. Both hands may take it at once and let go of it
// at once (grasp and release steps of "both").
struct Replay {
  const TaskSetup& s;
  std::string failure;
  int configurations = 0;

  bool run(const Plan& plan) {
    const geometry::RobotModel& robot = *s.robot;
    geometry::KinematicsData kin(robot);
    geometry::CollisionData data(*s.world);
    const geometry::CollisionGeometry geometry = collisionGeometry(*s.object);
    geometry::Pose T_world_object = s.task.initial_pose;
    std::optional<std::size_t> holder, second;  // arm indices
    geometry::Pose T_tcp_object = geometry::Pose::Identity();
    double support_z = T_world_object.translation().z();
    double destination_z = -1e9;  // where the hand holding it will put it down
    const auto arm = [&](const std::string& name) {
      for (std::size_t i = 0; i < robot.arms().size(); ++i)
        if (robot.arms()[i].name == name) return i;
      return std::size_t{0};
    };
    const auto tcp = [&](const Eigen::VectorXd& q, std::size_t a) {
      geometry::forwardKinematics(robot, q, kin);
      return kin.linkPose(robot.arms()[a].tcp);
    };
    for (std::size_t k = 0; k < plan.steps.size(); ++k) {
      const PlanStep& step = plan.steps[k];
      const Eigen::VectorXd& last = step.path.back();
      for (std::size_t w = 0; w + 1 <= step.path.size(); ++w) {
        const Eigen::VectorXd a = step.path[w], b = w + 1 < step.path.size() ? step.path[w + 1] : step.path[w];
        const int n = std::max(1, static_cast<int>(std::ceil((b - a).cwiseAbs().maxCoeff() / 0.005)));
        for (int i = 0; i <= n; ++i) {
          const Eigen::VectorXd q = a + (b - a) * (static_cast<double>(i) / n);
          ++configurations;
          if (auto v = robot.limitViolation(q, 1e-9)) return fail(k, step, *v);
          std::vector<geometry::MovableObject> objects;
          if (!holder) {
            objects.push_back({s.object->name, geometry, std::nullopt, T_world_object, {}, false});
          } else {
            geometry::MovableObject m{s.object->name,
                                      geometry,
                                      robot.arms()[*holder].tcp,
                                      T_tcp_object,
                                      handModel(robot, robot.arms()[*holder]).links,
                                      true};
            if (second) {
              const auto& more = handModel(robot, robot.arms()[*second]).links;
              m.touching_links.insert(m.touching_links.end(), more.begin(), more.end());
            }
            geometry::forwardKinematics(robot, q, kin);
            const double z = (kin.linkPose(robot.arms()[*holder].tcp) * T_tcp_object).translation().z();
            // Near a support (taking it off or putting it down) it touches it: skip the cell there.
            if (std::abs(z - support_z) < 0.031 || std::abs(z - destination_z) < 0.031) m.check_environment = false;
            objects.push_back(m);
          }
          const auto r = geometry::checkCollision(*s.world, data, q, objects);
          if (r.collision)
            return fail(k, step,
                        r.pairs.empty() ? "collision" : r.pairs.front().body_a + " <-> " + r.pairs.front().body_b);
        }
      }
      // The object's state after the step.
      if (step.kind == StepKind::kGrasp && step.arm == "both") {  // both hands close on it at once
        holder = 0, second = 1;
        T_tcp_object = tcp(last, *holder).inverse() * T_world_object;
        destination_z = putDownHeight(plan, k, "both", T_tcp_object, *holder);
      } else if (step.kind == StepKind::kRelease && step.arm == "both") {  // and let go at once
        if (!holder) return fail(k, step, "a release with nothing held");
        T_world_object = tcp(last, *holder) * T_tcp_object;
        holder.reset(), second.reset();
        support_z = T_world_object.translation().z();
      } else if (step.kind == StepKind::kGrasp) {
        holder = arm(step.arm);
        T_tcp_object = tcp(last, *holder).inverse() * T_world_object;
        destination_z = putDownHeight(plan, k, robot.arms()[*holder].name, T_tcp_object, *holder);
      } else if (step.kind == StepKind::kHandover) {
        const std::size_t giving = holder.value_or(robot.arms().size());
        for (std::size_t a = 0; a < robot.arms().size(); ++a)
          if (a != giving) second = a;
      } else if (step.kind == StepKind::kRelease && second && arm(step.arm) == *second) {
        second.reset();  // the second hand lets go, the first keeps it
      } else if (step.kind == StepKind::kRelease) {
        if (!holder) return fail(k, step, "a release with nothing held");
        T_world_object = tcp(last, holder.value()) * T_tcp_object;
        if (second) {  // the other hand has it now
          holder = second;
          second.reset();
          T_tcp_object = tcp(last, *holder).inverse() * T_world_object;
          support_z = -1e9;
          destination_z = putDownHeight(plan, k, robot.arms()[*holder].name, T_tcp_object, *holder);
        } else {
          holder.reset();
          support_z = T_world_object.translation().z();
        }
      }
    }
    return true;
  }

  // The object's height where the hand holding it next lets go (the start of its release step).
  double putDownHeight(const Plan& plan, std::size_t k, const std::string& releasing,
                       const geometry::Pose& T_tcp_object, std::size_t holder) const {
    for (std::size_t j = k + 1; j < plan.steps.size(); ++j) {
      if (plan.steps[j].kind != StepKind::kRelease || plan.steps[j].arm != releasing) continue;
      geometry::KinematicsData kin(*s.robot);
      geometry::forwardKinematics(*s.robot, plan.steps[j].path.front(), kin);
      return (kin.linkPose(s.robot->arms()[holder].tcp) * T_tcp_object).translation().z();
    }
    return -1e9;
  }

  bool fail(std::size_t k, const PlanStep& step, const std::string& what) {
    failure = "step " + std::to_string(k) + " (" + std::string(toString(step.kind)) + ", " + step.arm + "): " + what;
    return false;
  }
};

}  // namespace cellplan::planning
