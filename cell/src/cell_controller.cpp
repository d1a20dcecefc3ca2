#include "cell/cell_controller.h"

#include <sstream>

#include "execution/simulator_client.h"
#include "geometry/errors.h"

namespace cellplan::cell {

execution::RosControllerOptions rosControllerOptions(const RosNames& names, const geometry::RobotModel& robot) {
  execution::RosControllerOptions options;
  const auto take = [&](const std::map<std::string, std::string>& given, std::map<std::string, std::string>& into,
                        const char* what) {
    for (const auto& [name, ros_name] : given) {
      if (!robot.findGroup(name))
        throw geometry::InputError("cell.yaml ros." + std::string(what) + ": the robot " + robot.name() +
                                   " has no group '" + name + "'");
      into[name] = ros_name;
    }
  };
  take(names.actions, options.actions, "actions");
  take(names.hands, options.hands, "hands");
  if (names.joint_states) options.joint_states = *names.joint_states;
  return options;
}

CellController::CellController(const ControllerChoice& choice) : choice_(choice) {
  if (choice_.address.empty())
    simulator_.emplace(choice_.simulator, choice_.time_scale, choice_.scene, choice_.robot, choice_.plan);
}

std::unique_ptr<execution::Controller> CellController::connect(const geometry::RobotModel& robot,
                                                               double timeout_s) const {
  if (!choice_.ros_interface()) return std::make_unique<execution::SimulatorClient>(robot, address(), timeout_s);
  execution::RosControllerOptions options = rosControllerOptions(choice_.ros, robot);
  options.connect_timeout_s = std::min(options.connect_timeout_s, timeout_s);
  return execution::connectRosController(robot, options);
}

std::string CellController::address() const {
  if (simulator_) return simulator_->address();
  return choice_.ros_interface() ? "" : choice_.address;
}

bool CellController::alive() { return !simulator_ || simulator_->alive(); }

std::string CellController::description() const {
  if (choice_.ros_interface()) return "the cell's ROS interface";
  if (!simulator_) return "the controller at " + choice_.address;
  std::ostringstream s;
  s << "hironx-sim (time x" << choice_.time_scale << ")";
  return s.str();
}

}  // namespace cellplan::cell
