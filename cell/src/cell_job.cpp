#include "cell/cell_job.h"

#include <chrono>
#include <cmath>
#include <fstream>
#include <sstream>

#include "execution/trajectory_io.h"
#include "geometry/errors.h"
#include "geometry/pose.h"
#include "geometry/scene.h"
#include "perception/perceive.h"

namespace cellplan::cell {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

const char* toString(JobState state) {
  switch (state) {
    case JobState::kIdle:
      return "idle";
    case JobState::kRunning:
      return "running";
    case JobState::kDone:
      return "done";
    case JobState::kStopped:
      return "stopped";
    case JobState::kFailed:
      return "failed";
  }
  return "?";
}

const char* toString(CellStage stage) {
  switch (stage) {
    case CellStage::kPerception:
      return "perception";
    case CellStage::kPlanning:
      return "planning";
    case CellStage::kExecution:
      return "execution";
  }
  return "?";
}

namespace {

double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// The job's stages in a row; the result says how far it got. Every stage's time is kept, also of
// the one that failed.
class CellJob {
 public:
  CellJob(const CellJobRequest& request, const fs::path& work, const CellJobEvents& events)
      : in_(request), work_(work), events_(events) {}

  CellJobResult run() {
    try {
      planning::Task task = in_.task;
      std::optional<geometry::Scene> scene;
      if (!in_.dataset.empty()) scene = perceive(task);
      if (!plan(task, scene)) return std::move(out_);
      if (in_.controller) execute();
    } catch (const geometry::InputError& e) {
      fail(2, e.what());
    } catch (const execution::ControllerError& e) {
      fail(1, std::string("controller: ") + e.what());
    } catch (const TaskNotPossible& e) {
      fail(1, e.what());
    }
    return std::move(out_);
  }

 private:
  void begin(CellStage stage, const std::string& what) {
    stage_ = stage;
    if (events_.stage) events_.stage(stage, what);
  }
  void fail(int code, const std::string& why) { out_.exit = code, out_.reason = why, out_.failed_stage = stage_; }

  // The recording perceived for the task; the perceived cell written, and read back: planned in
  // the scene as written, so that plan and scene.json agree to the digit.
  geometry::Scene perceive(planning::Task& task) {
    begin(CellStage::kPerception, "perceiving " + in_.dataset.string());
    const auto t = Clock::now();
    const perception::Dataset dataset = perception::openDataset(in_.dataset, in_.dataset_options);
    for (const std::string& note : dataset.notes)
      if (events_.note) events_.note(note);
    out_.perceived = perceiveCell(dataset, task, in_.object, in_.perception, events_.perception);
    out_.perception_s = since(t);
    try {
      setUpTaskObject(*out_.perceived, std::move(task), in_.object);
    } catch (...) {
      perception::writePerceivedCell(out_.perceived->cell, work_ / "cell");  // what it saw, for the diagnosis
      throw;
    }
    perception::writePerceivedCell(out_.perceived->cell, work_ / "cell");
    if (!out_.perceived->object_mesh.empty())
      out_.perceived->task.object_mesh = work_ / "cell" / out_.perceived->object_mesh;
    task = out_.perceived->task;
    cell_scene_ = work_ / "cell/scene.json";
    geometry::Scene scene = geometry::readScene(cell_scene_);
    out_.perception_s = since(t);
    return scene;
  }

  bool plan(const planning::Task& task, std::optional<geometry::Scene>& scene) {
    begin(CellStage::kPlanning, "planning " + task.name + (scene ? " in the perceived cell" : " in its scene"));
    const auto t = Clock::now();
    if (!scene) scene = geometry::readScene(task.scene), cell_scene_ = task.scene;
    out_.planned = planTask(task, std::move(*scene), in_.seed.value_or(task.options.seed),
                            in_.time_limit.value_or(task.options.time_limit));
    const planning::ManipulationResult& result = out_.planned->result;
    writeGraph(work_ / "graph.dot", result.graphviz);
    if (result.found) planning::writePlan(work_ / "plan.json", *out_.planned->setup.robot, result.plan);
    out_.planning_s = since(t);
    if (!result.found) fail(1, "no plan: " + result.reason);
    return result.found;
  }

  void execute() {
    const PlannedTask& planned = *out_.planned;
    const planning::Plan& plan = planned.result.plan;
    auto t = Clock::now();
    const execution::TimingLimits limits = execution::timingLimits(*planned.setup.robot, in_.execution.timing);
    const execution::MotionChecker checker = execution::MotionChecker::forPlan(planned.setup.robot, plan);
    execution::writeTrajectory(work_ / "trajectory.json", checker, plan, limits);
    out_.timing_s = since(t);

    ControllerChoice choice = *in_.controller;
    if (choice.scene.empty()) choice.scene = cell_scene_.string();
    if (choice.robot.empty()) choice.robot = planned.setup.task.robot.string();
    if (choice.plan.empty() && plan.object) choice.plan = (work_ / "plan.json").string();
    const CellController controller(choice);
    out_.controller = controller.description();
    begin(CellStage::kExecution, "executing " + planned.setup.robot->name() + "'s plan on " + out_.controller);
    t = Clock::now();
    const std::unique_ptr<execution::Controller> connection = controller.connect(*planned.setup.robot);
    std::ofstream log(work_ / "execution.log");
    const execution::ExecutionEvents json_log =
        execution::jsonLog([&](const std::string& line) { log << line << std::endl; });
    const execution::ExecutionResult done =
        execution::executePlan(checker, plan, *connection, in_.execution, [&](const execution::ExecutionEvent& e) {
          json_log(e);
          if (events_.execution) events_.execution(e);
        });
    out_.execution_s = since(t);
    out_.executed = done;
    if (!done.ok) {
      return fail(1, "execution stopped at step " + std::to_string(*done.failed_step) + ": " + done.reason + "; " +
                         (done.stop_confirmed ? "" : "STOP NOT CONFIRMED: ") + done.stop);
    }
    out_.placement = measurePlacement(*connection, plan, planned.result.placed.T_world_object);
  }

  const CellJobRequest& in_;
  fs::path work_;
  const CellJobEvents& events_;
  CellJobResult out_;
  CellStage stage_ = CellStage::kPerception;
  fs::path cell_scene_;  // the scene the plan was made in, as a file
};

}  // namespace

std::optional<MeasuredPlacement> measurePlacement(execution::Controller& controller, const planning::Plan& plan,
                                                  const geometry::Pose& target) {
  if (!plan.object) return std::nullopt;
  const std::optional<execution::ObservedObject> seen = controller.observedObject();
  if (!seen) return std::nullopt;
  return MeasuredPlacement{(seen->pose.translation() - target.translation()).norm() * 1000,
                           geometry::rotationDistance(seen->pose.linear(), target.linear()) * 180 / M_PI,
                           seen->observer, seen->resting_on};
}

std::string describePlacement(const std::optional<MeasuredPlacement>& m, const std::string& controller) {
  if (!m) return "placement not measured: " + controller + " does not observe the object";
  std::ostringstream s;
  s.precision(1);
  s << std::fixed << "object put down " << m->error_mm << " mm, " << m->error_deg
    << " deg from the planned placement, measured by " << m->measured_by
    << (m->resting_on.empty() ? " (it rests on no support surface)" : " (resting on " + m->resting_on + ")");
  return s.str();
}

std::string placementOutcome(const CellJobResult& r) {
  return r.executed && r.executed->ok ? describePlacement(r.placement, r.controller) : "";
}

CellJobResult runCellJob(const CellJobRequest& request, const fs::path& work, const CellJobEvents& events) {
  return CellJob(request, work, events).run();
}

}  // namespace cellplan::cell
