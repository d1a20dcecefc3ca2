#pragma once
// hironx-sim: a simulated HiroNX controller in its own process, speaking line-delimited JSON-RPC
// 2.0 over TCP (one request or response per line, UTF-8, at most 1 MiB a line).
//
// Methods (params by name; radians, metres, seconds):
//   setJointAnglesOfGroup {group, angles, tm}        setJointAnglesSequenceOfGroup {group, angles:[[..]], tms}
//   waitInterpolationOfGroup {group}                 clearOfGroup {group, tm?}
//   setHandWidth {hand, width, tm}                   servoOn, servoOff, emergencyStop, goInitial {tm}, goOffPose {tm}
//   getJointAngles -> {names, angles}                isEmpty -> bool
//   acquireControl, releaseControl                   subscribe {period?} -> jointState notifications
// Motion commands are validated before anything moves: known group, sizes, finite values,
// position limits, velocity limits (mean speed per segment), servo on, no alarm, and, with a
// scene, no collision along the commanded motion. The first client to command motion (or to
// acquire control) holds control until it releases it or disconnects; others may read and
// subscribe. Error codes: -32700 parse error, -32600 invalid request, -32601 unknown method,
// -32602 invalid params, and ControllerError's codes (-32001 limit ... -32006 collision).

#include <cstdint>
#include <string>

namespace cellplan::execution {

struct SimulatorOptions {
  std::string robot;           // robot description file
  std::string scene;           // scene.json for collision checks of commanded motion; empty: none
  std::string host = "127.0.0.1";
  int port = 0;                // 0: any free port (printed on start)
  double time_scale = 1.0;     // simulated seconds per real second (10: ten times faster)
  int drop_after = -1;         // fault: close a client's connection after this many motion commands
  int delay_ms = 0;            // fault: answer each request this late
  int alarm_after = -1;        // fault: raise a servo alarm after this many motion commands
  std::size_t max_clients = 8;
};

// Serves until SIGINT or SIGTERM. Prints "hironx-sim listening on HOST:PORT" once ready.
int runSimulator(const SimulatorOptions& options);

}  // namespace cellplan::execution
