#include "simulator_motion.h"

#include <algorithm>
#include <cmath>

#include "execution/command_check.h"
#include "execution/controller.h"
#include "execution/motion_check.h"
#include "geometry/segment_check.h"

namespace cellplan::execution::sim {
namespace {

// Hoff-Arbib between rest points, as the real controller interpolates.
double minimumJerk(double s) { return s * s * s * (10 - 15 * s + 6 * s * s); }

constexpr double kObjectStep = 0.01;  // s of simulated time between two looks at the object

}  // namespace

MotionModel::MotionModel(std::shared_ptr<const geometry::RobotModel> robot,
                         std::vector<geometry::EnvironmentObject> environment, const planning::Plan::Object* object,
                         std::vector<geometry::SupportSurface> supports)
    : robot_(std::move(robot)),
      world_(robot_, std::move(environment)),
      collision_data_(world_),
      q_(robot_->defaultConfiguration()) {
  for (const auto& g : robot_->groups()) groups_[g.name];
  if (object) object_.emplace(*robot_, *object, q_, std::move(supports));
}

MotionEvents MotionModel::tick(double dt) {
  std::lock_guard lock(mutex_);
  // With an object to follow, in steps of at most kObjectStep of simulated time, however fast
  // the time runs: a grasp (the fingers closing, the arm still) is seen apart from the lift
  // that follows it, and the closed chain is checked along the motion, not only at its ticks.
  const int steps = object_ ? std::max(1, static_cast<int>(std::ceil(dt / kObjectStep))) : 1;
  MotionEvents events;
  for (int k = 0; k < steps; ++k) {
    advance(dt / steps);
    if (!object_) continue;
    HeldObject::Followed followed = object_->follow(q_);
    events.holds.insert(events.holds.end(), followed.changes.begin(), followed.changes.end());
    if (!followed.strained && !followed.dropped) continue;
    alarm_ = true;
    events.cause = followed.dropped ? "object dropped" : "object strained";
    events.fault = followed.dropped ? std::move(followed.dropped) : std::move(followed.strained);
    events.stop = clear(nullptr);
    break;
  }
  return events;
}

std::optional<ObjectState> MotionModel::objectState() const {
  std::lock_guard lock(mutex_);
  if (!object_) return std::nullopt;
  return ObjectState{object_->name(), object_->pose(), object_->heldBy(), object_->restingOn()};
}

void MotionModel::advance(double dt) {
  for (auto& [name, state] : groups_) {
    const auto& g = robot_->groupNamed(name);
    double left = dt;
    while (left > 0 && !state.queue.empty()) {
      Segment& s = state.queue.front();
      if (state.elapsed == 0.0) state.from = geometry::groupValues(g, q_);
      const double step = std::min(left, s.duration - state.elapsed);
      state.elapsed += step;
      left -= step;
      const double a = minimumJerk(std::clamp(state.elapsed / s.duration, 0.0, 1.0));
      geometry::setGroupValues(g, state.from + a * (s.target - state.from), q_);
      if (state.elapsed >= s.duration - 1e-12) state.queue.pop_front(), state.elapsed = 0.0;
    }
  }
  sim_time_ += dt;
}

bool MotionModel::handsIdle() const {
  for (const auto& arm : robot_->arms())
    if (arm.hand && !groups_.at(robot_->groups()[*arm.hand].name).queue.empty()) return false;
  return true;
}

JointState MotionModel::state() const {
  std::lock_guard lock(mutex_);
  return {q_, sim_time_, servo_, alarm_};
}

bool MotionModel::idle(const geometry::JointGroup* group) const {
  std::lock_guard lock(mutex_);
  if (group) return groups_.at(group->name).queue.empty();
  return std::all_of(groups_.begin(), groups_.end(), [](const auto& g) { return g.second.queue.empty(); });
}

void MotionModel::take(int client) {
  std::lock_guard lock(mutex_);
  if (controller_ != 0 && controller_ != client) {
    throw ControllerError(ControllerError::kBusy, "another client holds control of the robot");
  }
  controller_ = client;
}

bool MotionModel::release(int client) {
  std::lock_guard lock(mutex_);
  if (controller_ != client) return false;
  controller_ = 0;
  return true;
}

bool MotionModel::controls(int client) const {
  std::lock_guard lock(mutex_);
  return controller_ == client;
}

void MotionModel::servoOn() {
  std::lock_guard lock(mutex_);
  servo_ = true, alarm_ = false;
}

void MotionModel::servoOff() {
  std::lock_guard lock(mutex_);
  servo_ = false;
}

StopResult MotionModel::clear(const geometry::JointGroup* group) {
  bool moving = false;
  for (auto& [name, s] : groups_) {
    if (group && name != group->name) continue;
    moving = moving || !s.queue.empty();
    s.queue.clear(), s.elapsed = 0.0;
  }
  ++epoch_;
  return {moving, {q_, sim_time_, servo_, alarm_}};
}

StopResult MotionModel::stop(const geometry::JointGroup* group) {
  std::lock_guard lock(mutex_);
  return clear(group);
}

StopResult MotionModel::emergencyStop() {
  std::lock_guard lock(mutex_);
  servo_ = false;
  return clear(nullptr);
}

StopResult MotionModel::raiseAlarm() {
  std::lock_guard lock(mutex_);
  alarm_ = true;
  return clear(nullptr);
}

void MotionModel::requireReady(int client) const {
  if (alarm_) throw ControllerError(ControllerError::kServoAlarm, "servo alarm: call servoOn to reset");
  if (!servo_) throw ControllerError(ControllerError::kServoOff, "servo is off");
  if (controller_ != client) throw ControllerError(ControllerError::kBusy, "another client holds control of the robot");
}

void MotionModel::command(int client, const std::vector<GroupMotion>& motion, const std::atomic<bool>& cancel) {
  // 1. Where each group will be when its part starts (the end of what it has queued), and the
  // rest of the robot at the end of its queued motion, read under the lock.
  std::vector<Eigen::VectorXd> from;
  Eigen::VectorXd q_rest;
  std::uint64_t epoch = 0;
  // The object as both hands hold it, when they will all through this motion: no hand has
  // motion queued or in this command (otherwise tick()'s check is the one that holds).
  std::optional<HeldObject> chain;
  {
    std::lock_guard lock(mutex_);
    requireReady(client);
    q_rest = q_;
    for (const auto& [name, other] : groups_) {
      if (!other.queue.empty()) geometry::setGroupValues(robot_->groupNamed(name), other.queue.back().target, q_rest);
    }
    for (const auto& m : motion) from.push_back(geometry::groupValues(*m.group, q_rest));
    epoch = epoch_;
    const bool moves_a_hand = std::any_of(motion.begin(), motion.end(), [&](const GroupMotion& m) {
      return std::any_of(robot_->arms().begin(), robot_->arms().end(),
                         [&](const geometry::Arm& a) { return a.hand && &robot_->groups()[*a.hand] == m.group; });
    });
    if (object_ && object_->heldByBoth() && handsIdle() && !moves_a_hand) chain.emplace(*object_);
  }
  // 2. Every part checked, nothing queued yet, without the lock: the motion goes on meanwhile.
  for (std::size_t i = 0; i < motion.size(); ++i) {
    const auto& m = motion[i];
    if (m.angles.empty() || m.angles.size() != m.tms.size() || m.angles.size() != motion.front().angles.size()) {
      throw ControllerError(kInvalidParams, m.group->name + ": angles and tms differ in count or are empty");
    }
    Eigen::VectorXd a = from[i];
    for (std::size_t k = 0; k < m.angles.size(); ++k) {
      checkGroupPoint(*robot_, *m.group, a, m.angles[k], m.tms[k], k);
      a = m.angles[k];
    }
  }
  checkCollisionFree(q_rest, motion, from, chain ? &*chain : nullptr, cancel);
  // 3. Queued only if nothing changed the queues meanwhile (a stop, a clear, another command).
  std::lock_guard lock(mutex_);
  requireReady(client);
  if (epoch != epoch_) {
    throw ControllerError(ControllerError::kBusy,
                          "the robot was stopped while the command was checked: nothing queued");
  }
  for (const auto& m : motion) {
    auto& queue = groups_.at(m.group->name).queue;
    for (std::size_t k = 0; k < m.angles.size(); ++k) queue.push_back({m.angles[k], m.tms[k]});
  }
  ++epoch_;
}

// Segment by segment along the straight joint-space line, the rest of the robot where its queued
// motion ends: each segment proved free (geometry/segment_check.h), and a closed chain's strain
// looked at every kChainStep of the fastest point. The parts of a multi-group command (goInitial)
// have as many points each and move together, so their segments are checked together.
void MotionModel::checkCollisionFree(const Eigen::VectorXd& q_rest, const std::vector<GroupMotion>& motion,
                                     const std::vector<Eigen::VectorXd>& from, HeldObject* chain,
                                     const std::atomic<bool>& cancel) {
  const std::size_t points = motion.front().angles.size();
  Eigen::VectorXd q_a = q_rest, q_b = q_rest;
  for (std::size_t i = 0; i < motion.size(); ++i) geometry::setGroupValues(*motion[i].group, from[i], q_a);
  const auto refuse = [&](std::size_t k, const std::string& what) {
    std::string groups;
    for (const auto& m : motion) groups += (groups.empty() ? "" : ", ") + m.group->name;
    return ControllerError(ControllerError::kCollision,
                           "the motion of " + groups + what + " at point " + std::to_string(k) + ": ");
  };
  for (std::size_t k = 0; k < points; ++k) {
    if (cancel) throw ControllerError(ControllerError::kConnection, "hironx-sim is shutting down");
    for (std::size_t i = 0; i < motion.size(); ++i)
      geometry::setGroupValues(*motion[i].group, motion[i].angles[k], q_b);
    const geometry::SegmentCheck segment = geometry::checkSegment(world_, collision_data_, q_a, q_b);
    if (!segment.free) {
      const ControllerError e = refuse(k, " collides");
      throw ControllerError(e.code(), e.what() + segment.pair.body_a + " <-> " + segment.pair.body_b);
    }
    const int samples = chain ? std::max(1, static_cast<int>(std::ceil(segment.fastest / kChainStep))) : 0;
    for (int s = 1; s <= samples; ++s) {
      const std::optional<std::string> strained = chain->strain(q_a + (q_b - q_a) * (double(s) / samples));
      if (!strained) continue;
      const ControllerError e = refuse(k, " strains the object");
      throw ControllerError(e.code(), e.what() + *strained);
    }
    q_a = q_b;
  }
}

CommandQueue::CommandQueue(MotionModel& model) : model_(model), thread_([this] { run(); }) {}

CommandQueue::~CommandQueue() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  ready_.notify_all();
  thread_.join();
}

void CommandQueue::submit(int client, std::vector<GroupMotion> motion, Done done) {
  {
    std::lock_guard lock(mutex_);
    jobs_.push_back({client, std::move(motion), std::move(done)});
  }
  ready_.notify_all();
}

void CommandQueue::run() {
  for (;;) {
    std::unique_lock lock(mutex_);
    ready_.wait(lock, [&] { return stopping_ || !jobs_.empty(); });
    if (stopping_) return;
    Job job = std::move(jobs_.front());
    jobs_.pop_front();
    lock.unlock();
    std::optional<ControllerError> error;
    try {
      model_.command(job.client, job.motion, stopping_);
    } catch (const ControllerError& e) {
      error = e;
    } catch (const std::exception& e) {
      error = ControllerError(-32603, std::string("internal error: ") + e.what());
    }
    job.done(error);
  }
}

}  // namespace cellplan::execution::sim
