#pragma once
// The controller a cell job executes on: a hironx-sim of the job's own (started with the cell's
// scene for its collision checks, stopped with the job), a controller already running at
// HOST:PORT (hironx-sim or the real cell's bridge), or the cell's ROS interface.

#include <map>
#include <memory>
#include <optional>
#include <string>

#include "execution/controller.h"
#include "execution/ros_controller.h"
#include "execution/simulator_process.h"
#include "geometry/robot_model.h"

namespace cellplan::cell {

// The names of the cell's ROS interface as cell.yaml gives them (its ros: section); each one
// given replaces the default of its group or hand (ros_controller.h).
struct RosNames {
  std::map<std::string, std::string> actions, hands;  // group -> action, hand -> service
  std::optional<std::string> joint_states;
};

// The ROS controller's names: the defaults (hrpsys_ros_bridge's for HiroNX) with the cell's over
// them. Throws InputError for a group or hand the robot does not have.
execution::RosControllerOptions rosControllerOptions(const RosNames& names, const geometry::RobotModel& robot);

struct ControllerChoice {
  std::string
      address;   // HOST:PORT of a running controller; "ros": the cell's ROS interface; empty: a hironx-sim of its own
  RosNames ros;  // with "ros"
  std::string simulator;     // with a hironx-sim of its own: the binary,
  double time_scale = 20.0;  // its speed-up,
  std::string scene;         // the scene.json it checks motion against (empty: none)
  std::string robot;         // and the robot's description file (empty: hironx-sim's default),
  std::string plan;          // the plan.json whose object it follows in the hands (empty: none)

  bool ros_interface() const { return address == "ros"; }
};

class CellController {
 public:
  // Starts the job's own hironx-sim when the choice names no controller. Throws ControllerError
  // when it does not start.
  explicit CellController(const ControllerChoice& choice);
  CellController(const CellController&) = delete;
  CellController& operator=(const CellController&) = delete;

  // A new connection to the controller (timeout_s: how long connecting may take). Throws
  // ControllerError when it cannot connect, InputError for ROS names the robot does not have.
  std::unique_ptr<execution::Controller> connect(const geometry::RobotModel& robot, double timeout_s = 120.0) const;
  // HOST:PORT of a hironx-sim (its own or the given one); empty for the ROS interface.
  std::string address() const;
  // Whether the controller can still be reached: false once the job's own hironx-sim has ended.
  bool alive();
  // In words, for the progress lines: "hironx-sim (time x20)", "the cell's ROS interface", ...
  std::string description() const;

 private:
  ControllerChoice choice_;
  std::optional<execution::SimulatorProcess> simulator_;
};

}  // namespace cellplan::cell
