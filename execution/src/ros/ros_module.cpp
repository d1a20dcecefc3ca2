// The ROS module's one export (ros_module.h).
#include "ros_module.h"

namespace cellplan::execution {
namespace {

std::unique_ptr<Controller> connect(const geometry::RobotModel& robot, const RosControllerOptions& options) {
  return std::make_unique<RosController>(robot, options);
}

}  // namespace
}  // namespace cellplan::execution

extern "C" __attribute__((visibility("default"))) const cellplan::execution::RosModule* cellplan_ros_module() {
  using namespace cellplan::execution;
  static const RosModule table{kRosModuleVersion, &connect, &writePlanBagInModule, &runRosSimulatorInModule};
  return &table;
}
