// The cell job as the front ends run it (cell/cell_job.h) and its summary (cell/job_summary.h).
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <iostream>

#include "cell/cell_job.h"
#include "cell/job_summary.h"
#include "geometry/errors.h"
#include "planning/task.h"
#include "test_support.h"

namespace cellplan::cell {
namespace {

namespace fs = std::filesystem;

fs::path taskFile(const std::string& name) { return test::datasetsDir() / "tasks" / (name + ".json"); }

fs::path testFolder() { return fs::temp_directory_path() / ("cellplan-test-cell-job-" + std::to_string(::getpid())); }

// The test program's folders go with it.
struct RemovedAtExit {
  ~RemovedAtExit() {
    std::error_code ec;
    fs::remove_all(testFolder(), ec);
  }
} removed_at_exit;

// A fresh folder of the test's own.
fs::path workFolder(const std::string& name) {
  const fs::path dir = testFolder() / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::vector<std::string> lines(const fs::path& file) {
  std::ifstream in(file);
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

// Executed on a hironx-sim of the job's own: every step's event reaches the caller, the JSON
// log has the same events as lines, and the summary carries the plan's style and where it puts
// the object down.
TEST(CellJob, TaskPlannedAndExecutedReportsEveryStepToTheCallerAndTheLog) {
  CellJobRequest request;
  request.task = planning::readTask(taskFile("task1_right_cage_to_table"));
  request.controller = ControllerChoice{};
  request.controller->simulator = test::simulatorProgram();
  request.controller->time_scale = 100;
  std::vector<CellStage> stages;
  std::vector<execution::ExecutionEvent> events;
  CellJobEvents observe;
  observe.stage = [&](CellStage s, const std::string&) { stages.push_back(s); };
  observe.execution = [&](const execution::ExecutionEvent& e) { events.push_back(e); };
  const fs::path work = workFolder("executed");
  const CellJobResult job = runCellJob(request, work, observe);
  ASSERT_TRUE(job.ok()) << job.reason;
  EXPECT_EQ(stages,
            (std::vector<CellStage>{CellStage::kPlanning, CellStage::kExecution}));  // no recording: no perception
  const planning::Plan& plan = job.planned->result.plan;
  ASSERT_EQ(events.size(), plan.steps.size() + 1);  // the check, then each step
  EXPECT_TRUE(std::holds_alternative<execution::PlanChecked>(events.front()));
  EXPECT_TRUE(std::get<execution::PlanChecked>(events.front()).cell);  // hironx-sim and the check had the task's scene
  const std::vector<std::string> log = lines(work / "execution.log");
  ASSERT_EQ(log.size(), events.size());
  for (std::size_t i = 0; i < events.size(); ++i) EXPECT_EQ(log[i], execution::jsonLine(events[i]));
  EXPECT_TRUE(fs::exists(work / "plan.json") && fs::exists(work / "trajectory.json"));
  EXPECT_EQ(job.executed->steps_done, plan.steps.size());
  // hironx-sim followed the object from the executed joint angles and saw it come to rest.
  ASSERT_TRUE(job.placement.has_value());
  EXPECT_EQ(job.placement->measured_by, "hironx-sim");
  EXPECT_FALSE(job.placement->resting_on.empty());
  EXPECT_LT(job.placement->error_mm, 2.0);

  const JobSummary summary = summarise("task1", request, job, 1.5);
  EXPECT_EQ(summary.exit, 0);
  EXPECT_EQ(summary.style, plan.style);
  EXPECT_EQ(summary.steps, static_cast<int>(plan.steps.size()));
  EXPECT_GT(summary.planning_s, 0.0);
  EXPECT_EQ(summary.perception_s, 0.0);
  EXPECT_EQ(summary.placement_measured_by, "hironx-sim");
}

// The two-hand tasks: the object is taken, carried and put down by both hands at once, and
// where it ends is what hironx-sim saw, within 2 mm and 1 deg of the planned placement.
class TwoHandOutcome : public ::testing::TestWithParam<const char*> {};

TEST_P(TwoHandOutcome, IsMeasuredByTheSimulatorWithinTwoMillimetres) {
  CellJobRequest request;
  request.task = planning::readTask(taskFile(GetParam()));
  request.controller = ControllerChoice{};
  request.controller->simulator = test::simulatorProgram();
  request.controller->time_scale = 100;
  const CellJobResult job = runCellJob(request, workFolder(GetParam()));
  ASSERT_TRUE(job.ok()) << job.reason;
  const planning::Plan& plan = job.planned->result.plan;
  ASSERT_TRUE(
      std::any_of(plan.steps.begin(), plan.steps.end(), [](const planning::PlanStep& s) { return s.arm == "both"; }))
      << "style " << plan.style;
  ASSERT_TRUE(job.placement.has_value());
  std::cout << GetParam() << " (" << plan.style << "): " << placementOutcome(job) << "\n";
  EXPECT_EQ(job.placement->measured_by, "hironx-sim");
  EXPECT_FALSE(job.placement->resting_on.empty());
  EXPECT_LT(job.placement->error_mm, 2.0);
  EXPECT_LT(job.placement->error_deg, 1.0);
}

INSTANTIATE_TEST_SUITE_P(Tasks, TwoHandOutcome,
                         ::testing::Values("task4_tray_to_shelf", "task5_heavy_box_across_table",
                                           "task6_bar_end_for_end"));

// A controller that cannot observe the object (here a hironx-sim told of no plan): the outcome is
// "not measured", never a number from the plan.
TEST(CellJob, AControllerThatCannotObserveTheObjectLeavesThePlacementNotMeasured) {
  const planning::Task task = planning::readTask(taskFile("task1_right_cage_to_table"));
  execution::SimulatorProcess sim(test::simulatorProgram(), 100, task.scene.string(), task.robot.string());
  CellJobRequest request;
  request.task = task;
  request.controller = ControllerChoice{};
  request.controller->address = sim.address();
  const CellJobResult job = runCellJob(request, workFolder("not_measured"));
  ASSERT_TRUE(job.ok()) << job.reason;
  EXPECT_FALSE(job.placement.has_value());
  EXPECT_NE(placementOutcome(job).find("not measured"), std::string::npos) << placementOutcome(job);
  const JobSummary summary = summarise("task1", request, job, 1.0);
  EXPECT_EQ(summary.placement_measured_by, "not measured");
  EXPECT_FALSE(summary.placement_error_mm.has_value());
  EXPECT_NE(toJsonLine(summary).find("\"placement_error_mm\":null"), std::string::npos) << toJsonLine(summary);
}

TEST(CellJob, NoPlanIsExitOneInThePlanningStageWithTheReason) {
  CellJobRequest request;
  request.task = planning::readTask(taskFile("task_unreachable_target"));
  request.controller = ControllerChoice{};
  request.controller->simulator = test::simulatorProgram();
  const fs::path work = workFolder("unreachable");
  const CellJobResult job = runCellJob(request, work);
  EXPECT_EQ(job.exit, 1);
  EXPECT_EQ(job.failed_stage, CellStage::kPlanning);
  EXPECT_EQ(job.reason.rfind("no plan: ", 0), 0u) << job.reason;
  EXPECT_FALSE(job.executed.has_value());  // nothing ran on the controller
  EXPECT_FALSE(fs::exists(work / "plan.json"));
}

TEST(CellJob, ABadRecordingIsExitTwoInThePerceptionStage) {
  CellJobRequest request;
  request.task = planning::readTask(taskFile("task1_right_cage_to_table"));
  request.dataset = test::datasetsDir() / "recordings/paper_cell/depth/1.000000.png";  // a PNG without its camera
  const CellJobResult job = runCellJob(request, workFolder("bad_recording"));
  EXPECT_EQ(job.exit, 2);
  EXPECT_EQ(job.failed_stage, CellStage::kPerception);
  EXPECT_NE(job.reason.find("needs its camera"), std::string::npos) << job.reason;
}

TEST(JobSummary, ReadsBackWhatItWrites) {
  JobSummary s;
  s.job = "learn0-1234abcd", s.dataset = "/data/learn0.pcd", s.task = "/data/task.json";
  s.exit = 0, s.perception_s = 1.25, s.planning_s = 0.5, s.execution_s = 0.25, s.wall_s = 2.5;
  s.style = "handover", s.regrasps = 1, s.steps = 11, s.placement_error_mm = 0.4, s.placement_error_deg = 0.1;
  s.placement_measured_by = "hironx-sim";
  s.object = MovedObject{"object_2", "perceived", 0.5, true};
  s.robot_placed = true;
  const fs::path file = workFolder("summary") / "summary.json";
  writeJobSummary(file, s);
  const JobSummary back = readJobSummary(file);
  EXPECT_EQ(toJsonLine(back), toJsonLine(s));
  EXPECT_EQ(back.style, "handover");
  EXPECT_EQ(back.regrasps, 1);
  EXPECT_DOUBLE_EQ(*back.placement_error_mm, 0.4);
  ASSERT_TRUE(back.object.has_value());
  EXPECT_EQ(back.object->id, "object_2");
  EXPECT_EQ(back.object->source, "perceived");
  EXPECT_TRUE(back.object->mass_assumed);
  // A failed job has no plan: its optional fields stay absent.
  JobSummary failed;
  failed.job = "x", failed.exit = 137, failed.reason = "time limit 600 s";
  const JobSummary failed_back = parseJobSummary(toJsonLine(failed), "line");
  EXPECT_FALSE(failed_back.style || failed_back.regrasps || failed_back.placement_error_mm);
  EXPECT_EQ(failed_back.reason, "time limit 600 s");
}

TEST(JobSummary, RefusesWhatIsNotOne) {
  EXPECT_THROW(parseJobSummary("{\"format\": \"cellplan.task\", \"version\": 1}", "x"), geometry::InputError);
  EXPECT_THROW(parseJobSummary("{\"format\": \"cellplan.job_summary\", \"version\": 1}", "x"),
               geometry::InputError);  // no fields
  EXPECT_THROW(parseJobSummary("not json", "x"), geometry::InputError);
  std::string line = toJsonLine(JobSummary{});
  line.replace(line.find("\"exit\":0"), 8, "\"exit\":\"zero\"");
  EXPECT_THROW(parseJobSummary(line, "x"), geometry::InputError);
}

}  // namespace
}  // namespace cellplan::cell
