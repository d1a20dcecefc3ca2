// hironx-sim: the simulated HiroNX controller (execution/simulator.h has the protocol).

#include <CLI/CLI.hpp>
#include <iostream>

#include "configuration_input.h"
#include "execution/ros_simulator.h"
#include "execution/simulator.h"
#include "geometry/errors.h"

int main(int argc, char** argv) {
  CLI::App app{"hironx-sim: a simulated HiroNX controller speaking line-delimited JSON-RPC 2.0 over TCP"};
  cellplan::execution::SimulatorOptions options;
  options.robot = cellplan::app::defaultRobotPath();
  app.add_option("--robot", options.robot, "Robot description")->capture_default_str();
  app.add_option("--host", options.host, "Address to listen on")->capture_default_str();
  app.add_option("--port", options.port, "TCP port (0: any free one, printed)")->capture_default_str();
  // Ranges are checked by runSimulator, in one place for every caller (NaN passes CLI11's checks).
  app.add_option("--time-scale", options.time_scale, "Simulated seconds per real second")->capture_default_str();
  app.add_option("--scene", options.scene, "scene.json: refuse motion that collides with the cell");
  app.add_option("--plan", options.plan,
                 "plan.json: follow the object it handles in the hands; a motion that strains it while both "
                 "hands hold it is refused or stops the robot");
  app.add_option("--record", options.record, "Append every stop to this file as JSON lines");
  app.add_option("--max-clients", options.max_clients, "Connections served in full")->capture_default_str();
  app.add_option("--idle-timeout", options.idle_timeout_s, "Drop a client idle this long (s)")->capture_default_str();
  app.add_option("--drop-after", options.drop_after, "Fault: drop a client after N motion commands");
  app.add_option("--delay-ms", options.delay_ms, "Fault: answer every request but emergencyStop this late");
  app.add_option("--alarm-after", options.alarm_after, "Fault: servo alarm once, after N motion commands");
  bool ros = false;
  app.add_flag("--ros", ros,
               "Serve ROS instead (ROS_MASTER_URI): FollowJointTrajectory per group, /joint_states, the hand services");
  try {
    app.parse(argc, argv);
    return ros ? cellplan::execution::runRosSimulator(options) : cellplan::execution::runSimulator(options);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  } catch (const cellplan::geometry::InputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  }
}
