#include "cell_session.h"

#include <chrono>
#include <fstream>
#include <sstream>

#include "cell/cell_controller.h"
#include "cell/cell_stages.h"
#include "console/cell_views.h"
#include "console/json_text.h"
#include "execution/executor.h"
#include "execution/simulator_client.h"
#include "execution/time_parameterization.h"
#include "execution/trajectory_io.h"
#include "geometry/errors.h"
#include "geometry/file_io.h"
#include "planning/object_carry.h"
#include "planning/planning_io.h"

namespace cellplan::console {

namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

namespace {
constexpr std::size_t kDisplayPoints = 60000;  // what a browser turns around smoothly
constexpr double kTimelineStep = 0.1;          // s between the timeline's frames
}  // namespace

struct CellSession::Cell {
  std::string dataset;
  cell::PerceivedTask seen;        // the recording as perceived, before an object was set up in it
  planning::Task task;             // the task file's
  cell::PerceivedTask perceived;   // with the object to move set up; its robot is the cell's
  geometry::Scene planning_scene;  // scene.json as written
  std::string scene_json, cloud;
};

struct CellSession::PlanView {
  cell::PlannedTask planned;  // its setup's task has the object's initial pose
  std::string json, graph_svg;
  // Built once with the plan (its scene and object loaded), so that Execute starts at once.
  std::shared_ptr<const execution::MotionChecker> checker;
};

struct CellSession::Execution {
  std::optional<cell::CellController> controller;  // a hironx-sim of the console's own, or the one it was given
  // Under the session's mutex:
  bool stop_requested = false;
  std::string address;  // of the controller the run is on, once it is connected
  cell::JobState state = cell::JobState::kIdle;
  std::string message;
  std::size_t step = 0, steps = 0, resume_from = 0;
  std::vector<double> links, object, angles;  // the robot's links and the object, and the joint angles (rad)
};

CellSession::CellSession(const ConsoleOptions& options)
    : options_(options), folder_(options.datasets), execution_(std::make_shared<Execution>()) {
  fs::create_directories(options_.out);
  worker_ = std::thread([this] { work(); });
}

CellSession::~CellSession() {
  try {
    stop();
  } catch (const std::exception&) {
    // The controller is gone: nothing is moving on it.
  }
  {
    std::lock_guard lock(mutex_);
    quit_ = true;
  }
  wake_.notify_all();
  worker_.join();
}

void CellSession::start(const std::string& kind, std::function<void()> work) {
  {
    std::lock_guard lock(mutex_);
    if (job_.state == cell::JobState::kRunning)
      throw Conflict(job_.kind + " is running: wait for it to end (or press Stop)");
    job_ = Job{kind, cell::JobState::kRunning, "starting", "", 0, 0, 0};
    pending_ = std::move(work);
    // A Stop from now on is for this job; no run of it is connected yet.
    execution_->stop_requested = false, execution_->address.clear();
  }
  wake_.notify_all();
}

// One thread for the session's life runs the jobs: hironx-sim, started by a job, dies with the
// thread that started it (PR_SET_PDEATHSIG), so that thread must outlive the job.
void CellSession::work() {
  std::unique_lock lock(mutex_);
  for (;;) {
    wake_.wait(lock, [this] { return quit_ || pending_; });
    if (quit_) return;
    const std::function<void()> job = std::move(pending_);
    pending_ = nullptr;
    lock.unlock();
    const auto t = Clock::now();
    std::string error;
    try {
      job();
    } catch (const geometry::InputError& e) {
      error = e.what();
    } catch (const execution::ControllerError& e) {
      error = std::string("controller: ") + e.what();
    } catch (const cell::TaskNotPossible& e) {  // nothing to pick there, or no free spot: said as such
      error = e.what();
    } catch (const std::exception& e) {
      error = std::string("internal error: ") + e.what();
    } catch (...) {  // a library's own exception type: the job fails, the console stays up
      error = "internal error: an exception that is not a std::exception";
    }
    lock.lock();
    job_.state = error.empty() ? cell::JobState::kDone : cell::JobState::kFailed;
    job_.error = error;
    job_.seconds = std::chrono::duration<double>(Clock::now() - t).count();
    wake_.notify_all();
  }
}

void CellSession::progress(const std::string& stage, std::size_t done, std::size_t total) {
  std::lock_guard lock(mutex_);
  job_.stage = stage, job_.done = done, job_.total = total;
}

void CellSession::waitForJob() {
  std::unique_lock lock(mutex_);
  wake_.wait(lock, [this] { return job_.state != cell::JobState::kRunning; });
}

// ---- perception -------------------------------------------------------------------------

void CellSession::perceive(const std::string& dataset) {
  const fs::path path = folder_.resolve(dataset);
  start("perception", [this, dataset, path] { runPerception(dataset, path); });
}

void CellSession::runPerception(const std::string& name, const fs::path& path) {
  const auto task_of = options_.tasks.find(name);
  const fs::path task_file = task_of != options_.tasks.end() ? task_of->second : options_.task;
  progress("reading " + name);
  const perception::Dataset dataset = perception::openDataset(path);
  planning::Task task = planning::readTask(task_file);
  if (!options_.robot.empty()) task.robot = options_.robot;
  auto cell = std::make_shared<Cell>();
  cell->dataset = name;
  cell->task = task;
  cell->seen = cell::perceiveCell(
      dataset, task, cell::TaskObject{options_.robot_at, "", std::nullopt, false, {}, 1.0, true}, {},
      [this](const std::string& stage, std::size_t done, std::size_t total) { progress(stage, done, total); });
  cell->cloud = displayCloud(cell->seen.cell.cloud, kDisplayPoints);
  setUpObject(*cell, "");
  const std::string robot_json = jsonText(robotView(*cell->perceived.robot));

  auto fresh = std::make_shared<Execution>();  // a new cell: the simulator of the old one goes
  std::lock_guard lock(mutex_);
  cell_ = std::move(cell);
  robot_json_ = robot_json;
  plan_.reset();
  execution_.swap(fresh);
  ++scene_version_, ++plan_version_;
}

// The task's object (`object` empty) or a perceived one set up in the cell as perceived, then the
// cell written: what is on disk (hironx-sim's collision scene) is the cell in memory, and it is
// planned in the scene as written, as `run` plans.
void CellSession::setUpObject(Cell& cell, const std::string& object) {
  cell.perceived = cell.seen;
  cell::setUpTaskObject(cell.perceived, cell.task,
                        cell::TaskObject{options_.robot_at, object, std::nullopt, false, {}, 1.0, object.empty()});
  progress("writing the cell");
  perception::writePerceivedCell(cell.perceived.cell, options_.out / "cell");
  if (!cell.perceived.object_mesh.empty())
    cell.perceived.task.object_mesh = options_.out / "cell" / cell.perceived.object_mesh;
  cell.planning_scene = geometry::readScene(options_.out / "cell/scene.json");
  const planning::ObjectModel model = planning::loadObject(cell.perceived.task.object_mesh, cell.perceived.task.object);
  json view = sceneView(cell.perceived.cell.scene, model, cell.perceived.task.initial_pose);
  view["dataset"] = cell.dataset;
  view["task"] = cell.perceived.task.name;
  view["notes"] = cell.perceived.cell.notes;
  view["object"]["source"] = cell.perceived.object.source;
  view["stats"] = {{"frames", cell.perceived.cell.stats.frames},
                   {"points", cell.perceived.cell.stats.points_kept},
                   {"object_pieces_dropped", cell.perceived.object_pieces}};
  cell.scene_json = jsonText(view);
}

void CellSession::pickObject(const std::string& object) {
  std::shared_ptr<const Cell> cell;
  {
    std::lock_guard lock(mutex_);
    cell = cell_;
  }
  if (!cell) throw Conflict("there is no perceived cell yet: pick a recording first");
  (void)cell->seen.cell.scene.object(object);  // an id not perceived is refused here, naming those there are
  start("object", [this, object, cell] {
    auto picked = std::make_shared<Cell>(*cell);
    setUpObject(*picked, object);
    std::lock_guard lock(mutex_);
    cell_ = std::move(picked);
    plan_.reset();
    execution_->state = cell::JobState::kIdle, execution_->message.clear(), execution_->resume_from = 0;
    ++scene_version_, ++plan_version_;
  });
}

// ---- planning ---------------------------------------------------------------------------

void CellSession::plan(planning::PlacementTarget target) {
  std::shared_ptr<const Cell> cell;
  {
    std::lock_guard lock(mutex_);
    cell = cell_;
  }
  if (!cell) throw Conflict("there is no perceived cell yet: pick a recording first");
  cell::nameTargetSurface(cell->perceived.cell.scene, target);  // a point on no surface is refused here
  start("planning", [this, target, cell] { runPlanning(target, cell); });
}

void CellSession::runPlanning(planning::PlacementTarget target, std::shared_ptr<const Cell> cell) {
  {
    // The plan to the previous target goes: Execute must never run a plan the operator has
    // asked to replace, even when the new one fails.
    std::lock_guard lock(mutex_);
    plan_.reset();
    ++plan_version_;
    execution_->state = cell::JobState::kIdle, execution_->message.clear(), execution_->resume_from = 0;
  }
  planning::Task task = cell->perceived.task;
  task.target = target;
  task.target_pose.reset();
  progress("grasps, placements and the manipulation graph");
  auto view = std::make_shared<PlanView>();
  view->planned = cell::planTask(task, cell->planning_scene, options_.seed.value_or(task.options.seed),
                                 options_.time_limit.value_or(task.options.time_limit));
  const planning::ManipulationResult& result = view->planned.result;
  const geometry::RobotModel& robot = *view->planned.setup.robot;
  if (!result.graphviz.empty()) {
    if (const auto svg = cell::writeGraph(options_.out / "graph.dot", result.graphviz))
      view->graph_svg = geometry::readTextFile(*svg);
  }
  if (!result.found) throw geometry::InputError("no plan: " + result.reason);
  progress("timing the trajectory");
  planning::writePlan(options_.out / "plan.json", robot, result.plan);
  const execution::TimingLimits limits = execution::timingLimits(robot, options_.timing);
  view->checker = std::make_shared<const execution::MotionChecker>(
      execution::MotionChecker::forPlan(view->planned.setup.robot, result.plan));
  execution::writeTrajectory(options_.out / "trajectory.json", *view->checker, result.plan, limits);

  // The timeline: the robot's links and the object every kTimelineStep, step after step.
  json plan =
      timelineView(robot, result.plan, execution::timePlan(result.plan, limits), task.initial_pose, kTimelineStep);
  plan.update(json{{"style", result.plan.style},
                   {"regrasps", result.stats.regrasps},
                   {"path", result.path},
                   {"target", poseArray(result.placed.T_world_object)},
                   {"seconds", view->planned.seconds},
                   {"graph", !view->graph_svg.empty()}});
  view->json = jsonText(plan);
  std::lock_guard lock(mutex_);  // jobs run one at a time: the cell is still the one planned in
  plan_ = std::move(view);
  ++plan_version_;
  execution_->state = cell::JobState::kIdle, execution_->message.clear(), execution_->resume_from = 0;
}

// ---- execution --------------------------------------------------------------------------

void CellSession::execute(bool resume) {
  std::shared_ptr<const PlanView> plan;
  {
    std::lock_guard lock(mutex_);
    plan = plan_;
    if (resume && execution_->state != cell::JobState::kStopped && execution_->state != cell::JobState::kFailed)
      throw Conflict("there is nothing to resume: the plan has not been stopped");
  }
  if (!plan) throw Conflict("there is no plan yet: set a target and press Plan");
  start("execution", [this, resume, plan] { runExecution(resume, plan); });
}

void CellSession::runExecution(bool resume, std::shared_ptr<const PlanView> view) {
  const geometry::RobotModel& robot = *view->planned.setup.robot;
  const planning::Plan& plan = view->planned.result.plan;
  std::shared_ptr<Execution> run;  // its own hold on it: stop() may read it from another thread
  std::size_t first = 0;
  {
    std::lock_guard lock(mutex_);
    run = execution_;
    first = resume ? run->resume_from : 0;
    run->state = cell::JobState::kRunning, run->message.clear(), run->step = first, run->steps = plan.steps.size();
  }
  Execution& ex = *run;
  // Whatever ends the run early (hironx-sim not starting, its connection lost) leaves it failed,
  // with the reason, rather than running.
  try {
    if (!resume || !ex.controller || !ex.controller->alive()) {
      // A fresh run of the console's own hironx-sim starts from the robot at rest in a fresh
      // simulator with the perceived cell. A controller of the cell's own: the robot is wherever
      // it is; the executor refuses a step the robot is not on.
      progress(options_.controller.empty() ? "starting hironx-sim" : "connecting");
      ex.controller.reset();
      ex.controller.emplace(cell::ControllerChoice{options_.controller,
                                                   {},
                                                   options_.simulator,
                                                   options_.time_scale,
                                                   (options_.out / "cell/scene.json").string(),
                                                   view->planned.setup.task.robot.string(),
                                                   plan.object ? (options_.out / "plan.json").string() : ""});
      if (options_.controller.empty()) first = 0;
    }
    const std::string address = ex.controller->address();
    const std::unique_ptr<execution::Controller> connection = ex.controller->connect(robot);
    execution::Controller& controller = *connection;
    // The page's view of the robot: its own connection, which only reads, with a short timeout.
    execution::SimulatorClient watch(robot, address, 2.0);
    {
      std::lock_guard lock(mutex_);
      ex.address = address;
      if (ex.stop_requested) {  // Stop came while connecting: nothing has moved
        ex.state = cell::JobState::kStopped, ex.message = "stopped by the operator before it moved",
        ex.resume_from = first;
        return;
      }
    }
    if (resume) controller.servoOn();  // the emergency stop turned the servos off

    // Where the object is: carried along the steps already done.
    planning::ObjectCarry carry(robot, view->planned.setup.task.initial_pose);
    for (std::size_t i = 0; i < first; ++i) carry.at(plan.steps[i].path.back()), carry.finish(plan.steps[i]);
    std::mutex carry_mutex;
    std::atomic<bool> running{true};
    std::thread monitor([&] {
      while (running) {
        try {
          const Eigen::VectorXd q = watch.jointAngles();
          std::vector<double> links = linkPoses(robot, q), object;
          // Where hironx-sim saw the object; the plan's carry only for a controller that cannot say.
          if (const std::optional<execution::ObservedObject> seen = watch.observedObject()) {
            object = poseArray(seen->pose);
          } else {
            std::lock_guard c(carry_mutex);
            object = poseArray(carry.at(q));
          }
          std::lock_guard lock(mutex_);
          ex.links = std::move(links), ex.object = std::move(object);
          ex.angles.assign(q.data(), q.data() + q.size());
        } catch (const std::exception&) {
          return;  // the controller went away: the executor reports it
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      }
    });
    // However the run ends, the monitor ends with it.
    struct Joined {
      std::atomic<bool>& running;
      std::thread& thread;
      ~Joined() {
        running = false;
        thread.join();
      }
    } joined{running, monitor};

    progress("executing");
    std::ofstream log(options_.out / "execution.log", std::ios::app);
    const execution::ExecutionEvents json_log =
        execution::jsonLog([&](const std::string& line) { log << line << std::endl; });
    execution::ExecutionOptions options;
    options.timing = options_.timing;
    options.resume_from = first;
    options.resume = resume;
    const execution::ExecutionResult done =
        execution::executePlan(*view->checker, plan, controller, options, [&](const execution::ExecutionEvent& event) {
          json_log(event);
          const auto* step = std::get_if<execution::StepDone>(&event);
          if (!step) return;
          {
            std::lock_guard c(carry_mutex);
            carry.finish(plan.steps[step->step]);
          }
          std::lock_guard lock(mutex_);
          ex.step = step->step + 1;
        });
    if (done.ok) {
      const std::string outcome =
          cell::describePlacement(cell::measurePlacement(controller, plan, view->planned.result.placed.T_world_object),
                                  ex.controller->description());
      std::lock_guard lock(mutex_);
      ex.state = cell::JobState::kDone, ex.message = "the plan ran to its end; " + outcome;
      return;
    }
    std::lock_guard lock(mutex_);
    ex.resume_from = *done.failed_step;
    const std::string where = "step " + std::to_string(*done.failed_step + 1) + " (" +
                              std::string(planning::toString(plan.steps[*done.failed_step].kind)) + ")";
    if (ex.stop_requested) {
      ex.state = cell::JobState::kStopped, ex.message = "stopped by the operator at " + where;
      return;
    }
    ex.state = cell::JobState::kFailed, ex.message = "execution stopped at " + where + ": " + done.reason;
    throw execution::ControllerError(0, ex.message);
  } catch (const std::exception& e) {
    std::lock_guard lock(mutex_);
    if (ex.state == cell::JobState::kRunning) ex.state = cell::JobState::kFailed, ex.message = e.what();
    throw;
  }
}

CellSession::Stopped CellSession::stop() {
  std::string address;
  std::shared_ptr<const geometry::RobotModel> robot;
  {
    std::lock_guard lock(mutex_);
    // A run accepted but not connected yet sees it before it moves.
    execution_->stop_requested = true;
    const bool executing = job_.state == cell::JobState::kRunning && job_.kind == "execution";
    if (!executing && execution_->state != cell::JobState::kRunning) return Stopped::kNothingRunning;
    address = execution_->address;
    robot = cell_->perceived.robot;
  }
  if (address.empty()) return Stopped::kBeforeMoving;
  // A connection of its own, so that a Stop never waits behind the page's view of the robot or
  // the executor's commands.
  execution::SimulatorClient controller(*robot, address, 2.0);
  const std::string answer = controller.call("emergencyStop", "{}");
  if (answer != "true")
    throw execution::ControllerError(0, "the controller answered the emergency stop with " + answer.substr(0, 200));
  const Eigen::VectorXd before = controller.jointAngles();
  std::this_thread::sleep_for(kStillFor);
  // Still: no joint moved more than kStillTolerance (a stopped joint's angle can differ in its
  // last bits between two reports; a joint still moving at 1 mrad/s shows over kStillFor).
  const double moved = (controller.jointAngles() - before).cwiseAbs().maxCoeff();
  if (moved > kStillTolerance) {
    std::ostringstream why;
    why << "the arms still move after the emergency stop (a joint moved " << moved << " rad in " << kStillFor.count()
        << " ms)";
    throw execution::ControllerError(0, why.str());
  }
  return Stopped::kConfirmed;
}

// ---- views ------------------------------------------------------------------------------

json CellSession::status() const {
  std::lock_guard lock(mutex_);
  json job = nullptr;
  if (!job_.kind.empty())
    job = {{"kind", job_.kind},      {"state", cell::toString(job_.state)},
           {"stage", job_.stage},    {"done", job_.done},
           {"total", job_.total},    {"error", job_.error},
           {"seconds", job_.seconds}};
  const Execution& ex = *execution_;
  json execution{{"state", cell::toString(ex.state)}, {"message", ex.message}, {"step", ex.step}, {"steps", ex.steps}};
  if (!ex.links.empty())
    execution["links"] = ex.links, execution["object"] = ex.object, execution["angles"] = ex.angles;
  return {{"job", job},
          {"dataset", cell_ ? cell_->dataset : ""},
          {"scene_version", scene_version_},
          {"plan_version", plan_version_},
          {"has_plan", plan_ != nullptr},
          {"execution", execution}};
}

json CellSession::datasets() const {
  json list = json::array();
  for (const auto& d : folder_.list()) list.push_back({{"name", d.name}, {"kind", d.kind}});
  std::lock_guard lock(mutex_);
  return {{"folder", folder_.root().string()}, {"datasets", list}, {"current", cell_ ? cell_->dataset : ""}};
}

std::string CellSession::sceneJson() const {
  std::lock_guard lock(mutex_);
  return cell_ ? cell_->scene_json : "";
}
std::string CellSession::cloudBytes() const {
  std::lock_guard lock(mutex_);
  return cell_ ? cell_->cloud : "";
}
std::string CellSession::robotJson() const {
  std::lock_guard lock(mutex_);
  return robot_json_;
}
std::string CellSession::planJson() const {
  std::lock_guard lock(mutex_);
  return plan_ ? plan_->json : "";
}
std::string CellSession::graphSvg() const {
  std::lock_guard lock(mutex_);
  return plan_ ? plan_->graph_svg : "";
}

}  // namespace cellplan::console
