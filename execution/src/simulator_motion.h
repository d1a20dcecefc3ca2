#pragma once
// hironx-sim's robot: joint state, per-group motion queues, servo, alarm and control, and the
// checks a motion command passes before it is queued. Thread-safe: every public member takes the
// model's one mutex for a short, bounded time (no I/O, no sleeping, no collision check under it),
// so the interpolation thread and an emergency stop never wait behind a command being checked.

#include <Eigen/Core>
#include <atomic>
#include <condition_variable>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "execution/controller.h"
#include "execution/simulator.h"
#include "geometry/collision_world.h"
#include "geometry/robot_model.h"
#include "geometry/scene.h"
#include "planning/plan.h"
#include "simulator_object.h"

namespace cellplan::execution::sim {

// One group's part of a motion command: points and the duration of the segment ending at each.
struct GroupMotion {
  const geometry::JointGroup* group = nullptr;
  std::vector<Eigen::VectorXd> angles;
  std::vector<double> tms;
};

struct JointState {
  Eigen::VectorXd q;
  double time = 0.0;  // simulated seconds since start
  bool servo = true;
  bool alarm = false;
};

// What a stop found: whether anything was moving, and where the robot is now.
struct StopResult {
  bool moving = false;
  JointState state;
};

// What a step of the motion did to the object (simulator_object.h): hands that took hold of it
// or let go, in words, and the stop it caused when it strained it (why, and the stop).
struct MotionEvents {
  std::vector<std::string> holds;
  std::optional<std::string> fault;  // why the robot stopped on its own
  std::string cause;                 // the fault's kind: "object strained" or "object dropped"
  StopResult stop;
};

// The followed object now (getObjectPose): where it is, which hands hold it, what it rests on.
struct ObjectState {
  std::string name;
  geometry::Pose pose;
  std::vector<std::string> held_by;
  std::string resting_on;  // empty: held, or not yet moved
};

class MotionModel {
 public:
  // environment: the cell's objects (may be empty); self-collision is always checked. object: the
  // one a plan handles, followed as the hands hold it (simulator_object.h); null: none. supports:
  // the scene's support surfaces, on which a let-go object must come to rest.
  MotionModel(std::shared_ptr<const geometry::RobotModel> robot, std::vector<geometry::EnvironmentObject> environment,
              const planning::Plan::Object* object = nullptr, std::vector<geometry::SupportSurface> supports = {});

  const geometry::RobotModel& robot() const { return *robot_; }

  // Advances every group's motion by dt simulated seconds. When the motion strains the object
  // both hands hold, or a hand lets it go where nothing holds it up (a drop), every group stops
  // and the alarm is raised (until servoOn): the fault.
  MotionEvents tick(double dt);
  JointState state() const;
  std::optional<ObjectState> objectState() const;      // nullopt: no object is followed
  bool idle(const geometry::JointGroup* group) const;  // nullptr: every group

  // Control: the first client to command motion holds it until it releases it or goes.
  void take(int client);     // throws ControllerError kBusy when another client holds it
  bool release(int client);  // true when the client held control
  bool controls(int client) const;

  void servoOn();   // also clears an alarm
  void servoOff();  // refuses motion from now on (what is queued runs out, as before)
  // Clears the motion of one group (nullptr: every group) at once.
  StopResult stop(const geometry::JointGroup* group);
  StopResult emergencyStop();  // every group, and the servo off
  StopResult raiseAlarm();     // every group, and the alarm set until servoOn

  // Validates every group's part (servo, alarm, control, sizes, limits, collision of the whole
  // motion), then queues all of them or none. Runs its collision checks without the lock, so
  // call it from one thread only (it owns the collision scratch space). cancel: give up early.
  void command(int client, const std::vector<GroupMotion>& motion, const std::atomic<bool>& cancel);

 private:
  struct Segment {
    Eigen::VectorXd target;
    double duration;
  };
  struct GroupState {
    std::deque<Segment> queue;
    double elapsed = 0.0;
    Eigen::VectorXd from;
  };
  void requireReady(int client) const;                  // under the lock
  void advance(double dt);                              // every group's motion, under the lock
  StopResult clear(const geometry::JointGroup* group);  // under the lock
  // chain: the object as both hands hold it through the whole motion, or null.
  void checkCollisionFree(const Eigen::VectorXd& q_rest, const std::vector<GroupMotion>& motion,
                          const std::vector<Eigen::VectorXd>& from, HeldObject* chain, const std::atomic<bool>& cancel);
  bool handsIdle() const;  // under the lock

  std::shared_ptr<const geometry::RobotModel> robot_;
  geometry::CollisionWorld world_;
  geometry::CollisionData collision_data_;  // command()'s alone
  mutable std::mutex mutex_;
  Eigen::VectorXd q_;
  std::map<std::string, GroupState> groups_;
  bool servo_ = true, alarm_ = false;
  int controller_ = 0;       // client id in control; 0: none
  std::uint64_t epoch_ = 0;  // counts changes of the queues other than ticks: a checked command is stale when it moved
  double sim_time_ = 0.0;
  std::optional<HeldObject> object_;
};

// Motion commands checked and queued one at a time on a thread of their own, off the servers'
// loops and callbacks (MotionModel::command must be called from one thread, and a check takes
// many ms for a long sequence): both of hironx-sim's servers submit to one. done runs on that
// thread with the command's error, if any.
class CommandQueue {
 public:
  using Done = std::function<void(std::optional<ControllerError>)>;
  explicit CommandQueue(MotionModel& model);
  ~CommandQueue();  // gives up the command being checked, drops the rest
  void submit(int client, std::vector<GroupMotion> motion, Done done);

 private:
  struct Job {
    int client;
    std::vector<GroupMotion> motion;
    Done done;
  };
  void run();
  MotionModel& model_;
  std::mutex mutex_;
  std::condition_variable ready_;
  std::deque<Job> jobs_;
  std::atomic<bool> stopping_{false};
  std::thread thread_;  // last: starts once the rest is built
};

// What both of hironx-sim's servers (JSON-RPC and ROS) start from, in simulator.cpp: the
// options' ranges (InputError naming the option), the robot and its cell (InputError for a bad
// robot or scene), and the interpolation loop, in real time times time_scale, until stop.
void checkOptions(const SimulatorOptions& options);
std::unique_ptr<MotionModel> motionModelFor(const SimulatorOptions& options);
// on_events: what each tick() did to the object, when it did anything, on the interpolation thread.
void interpolate(MotionModel& model, double time_scale, const std::atomic<bool>& stop,
                 const std::function<void(const MotionEvents&)>& on_events);

}  // namespace cellplan::execution::sim
