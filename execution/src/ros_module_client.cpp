// The real cell's interface as the front ends call it (ros_controller.h, ros_simulator.h,
// bag_export.h): through the ROS module (src/ros/ros_module.h), so that only the commands that
// speak ROS load ROS 1's libraries.
#include "execution/bag_export.h"
#include "execution/ros_controller.h"
#include "execution/ros_simulator.h"
#include "geometry/module_loader.h"
#include "ros/ros_module.h"

namespace cellplan::execution {
namespace {

const RosModule& rosModule() {
  return geometry::loadModule<RosModule>(CELLPLAN_ROS_MODULE, "cellplan_ros_module", kRosModuleVersion);
}

}  // namespace

std::unique_ptr<Controller> connectRosController(const geometry::RobotModel& robot,
                                                 const RosControllerOptions& options) {
  return rosModule().connect(robot, options);
}

double writePlanBag(const std::filesystem::path& file, const MotionChecker& checker, const planning::Plan& plan,
                    const TimingLimits& limits, const std::vector<Eigen::Vector3d>& object_path, double sample_period) {
  return rosModule().writePlanBag(file, checker, plan, limits, object_path, sample_period);
}

int runRosSimulator(const SimulatorOptions& options) { return rosModule().runSimulator(options); }

}  // namespace cellplan::execution
