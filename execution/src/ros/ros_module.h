#pragma once
// The ROS module's interface. Everything that speaks ROS 1 (the ROS controller, hironx-sim's ROS
// server, the plan's bag export) is built as a module of its own (ros_module.cpp, C++17), loaded
// with dlopen the first time a command uses the real cell's interface (ros_module_client.cpp;
// geometry/module_loader.h says why). Both sides include this header: no ROS type and nothing past
// C++17 here.
#include <Eigen/Core>
#include <filesystem>
#include <memory>
#include <vector>

#include "execution/controller.h"
#include "execution/motion_check.h"
#include "execution/ros_controller.h"
#include "execution/simulator.h"
#include "execution/time_parameterization.h"
#include "planning/plan.h"

namespace cellplan::execution {

// The module's own versions of the public functions (bag_export.h, ros_simulator.h).
double writePlanBagInModule(const std::filesystem::path& file, const MotionChecker& checker, const planning::Plan& plan,
                            const TimingLimits& limits, const std::vector<Eigen::Vector3d>& object_path,
                            double sample_period);
int runRosSimulatorInModule(const SimulatorOptions& options);

struct RosModule {
  int version;
  std::unique_ptr<Controller> (*connect)(const geometry::RobotModel& robot, const RosControllerOptions& options);
  double (*writePlanBag)(const std::filesystem::path& file, const MotionChecker& checker, const planning::Plan& plan,
                         const TimingLimits& limits, const std::vector<Eigen::Vector3d>& object_path,
                         double sample_period);
  int (*runSimulator)(const SimulatorOptions& options);
};
// Raised when RosModule or a type it passes changes, so that a stale module is refused.
constexpr int kRosModuleVersion = 1;

}  // namespace cellplan::execution

extern "C" const cellplan::execution::RosModule* cellplan_ros_module();
