#pragma once
// hironx-sim: a simulated HiroNX controller in its own process, speaking line-delimited JSON-RPC
// 2.0 over TCP (one request or response per line, UTF-8, at most 1 MiB a line, brackets nested
// at most 16 deep).
//
// Methods (params by name; radians, metres, seconds):
//   setJointAnglesOfGroup {group, angles, tm}        setJointAnglesSequenceOfGroup {group, angles:[[..]], tms}
//   setJointAnglesSequenceOfGroups {groups:[..], angles:[[[..]..] per group], tms}: the groups on one
//     time line, checked whole and queued together (both arms carrying one object)
//   waitInterpolationOfGroup {group}                 clearOfGroup {group, tm?}
//   setHandWidth {hand, width, tm}                   servoOn, servoOff, emergencyStop, goInitial {tm}, goOffPose {tm}
//   getJointAngles -> {names, angles, time, servo, alarm}   isEmpty -> bool
//   getObjectPose -> {name, position [x,y,z], rotation [9, row-major], held_by [arms], resting_on (surface
//     or null)}: the followed object (--plan) as the executed motion moved it; -32007 without one
//   acquireControl {watchdog_s?}, releaseControl     subscribe {period?} -> jointState notifications
// Numbers: every tm in (0, 3600] s, a subscription's period in [0.005, 10] simulated s (default
// 0.05), a hand's width within twice its finger joint's limits; anything else is -32602.
//
// Motion commands are validated before anything moves: known group, sizes, finite values,
// position limits, velocity limits (mean speed per segment), servo on, no alarm, no
// self-collision and, with a scene, no collision with the cell along the commanded motion. A
// command of several groups (goInitial, goOffPose) is checked whole and queued all or nothing.
// clearOfGroup stops its group at once; emergencyStop stops every group and turns the servo off;
// a raised alarm (--alarm-after) stops every group until servoOn.
//
// Control: the first client to command motion (or to acquire control) holds it until it releases
// it or its connection ends. When the connection of the client in control ends for any reason
// (closed, broken, dropped for not reading, the --drop-after fault), every group's motion is
// cleared at once and control is released, as a real controller's watchdog stops the arms.
// acquireControl {watchdog_s} (0.05 to 60 s) adds a heartbeat: while the client holds control,
// a request (any: getJointAngles will do) must arrive at least that often, or every group stops
// and control is released (cause "watchdog") though the connection stays.
//
// Connections: requests of one connection are answered in order (a waitInterpolationOfGroup, or
// a motion command being checked, holds the ones after it), except emergencyStop: it is served on
// arrival, even as the last bytes before the client closes, and never delayed by --delay-ms.
// No client can hold up another: a client whose unread answers pass 1 MiB, or whose oldest
// unread line is 2 s old, is dropped; a client with no control, no subscription and no request
// for --idle-timeout seconds is dropped. Beyond max_clients connections, up to 64 more are
// accepted for one second each and served emergencyStop and getJointAngles only (other methods:
// -32004), so that a stop always gets through; further ones get a -32004 line and are closed.
//
// With --plan, the object the plan handles (its mesh, scale and start pose) is followed from the
// executed joint angles: a hand whose fingers close with its TCP at the object holds it, opening
// lets go. While both hands hold it, their relative pose must stay the one they took it with,
// within 1 mm and 0.5 deg: a motion command that would strain it is refused (-32006) when the
// hands' state through it is known, and a motion that does strain it stops every group and
// raises the servo alarm (cause "object strained"), as the real arms would fault on the load.
// With --scene too, a hand that lets go of the object while no other holds it must leave it
// resting stably on a support surface (planning/support_check.h): else it falls, every group
// stops and the alarm is raised (cause "object dropped"). Let go of where it is supported, it
// settles onto the surface's plane and rests there: getObjectPose reports it, the measured outcome.
//
// Every stop (emergencyStop, clearOfGroup, controller disconnected, dropped, watchdog, alarm, a
// strained object) is
// a line on stderr and, with --record FILE, a JSON line appended to FILE and flushed at once:
//   {"cause", "detail" (the group, the reason), "client", "wall_ms" (system clock, ms since the
//    epoch), "sim_time", "moving" (whether any group had motion queued), "angles" (where the
//    robot stopped)}
//
// Error codes: -32700 parse error, -32600 invalid request (also: too long, nested too deep),
// -32601 unknown method, -32602 invalid params, and ControllerError's codes (-32001 limit ...
// -32006 collision).

#include <cstdint>
#include <string>

namespace cellplan::execution {

// The longest request line hironx-sim reads (bytes, the newline included): a client splits a
// longer command (SimulatorClient), a longer line is answered with an error and no id.
inline constexpr std::size_t kMaxRequestBytes = 1 << 20;

struct SimulatorOptions {
  std::string robot;   // robot description file
  std::string scene;   // scene.json for collision checks of commanded motion; empty: none
  std::string plan;    // plan.json: the object it handles is followed in the hands (below); empty: none
  std::string record;  // JSON lines of every stop, appended; empty: none
  std::string host = "127.0.0.1";
  int port = 0;             // 0: any free port (printed on start)
  double time_scale = 1.0;  // simulated seconds per real second (10: ten times faster)
  int drop_after = -1;      // fault: close a client's connection after this many motion commands
  int delay_ms = 0;         // fault: answer each request but emergencyStop this late
  int alarm_after = -1;     // fault: raise a servo alarm once, after this many motion commands
  std::size_t max_clients = 64;
  double idle_timeout_s = 30.0;  // a client with no control, subscription or request is dropped after this
};

// Serves until SIGINT or SIGTERM. Prints "hironx-sim listening on HOST:PORT" once ready.
// Throws geometry::InputError for a bad option, robot or scene.
int runSimulator(const SimulatorOptions& options);

}  // namespace cellplan::execution
