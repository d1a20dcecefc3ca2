// Plans tasks over seeds and checks each plan twice, as every route to a robot would (the motion
// check's proof) and by an independent replay of its executed motion: every chord the controller
// is sent, sampled every 0.1 mm of its fastest point (robot or held object) with exact collision
// tests, the object followed from the fingers. A plan the planner made must pass both.
//   replay_plans SEEDS TASK.json...   (SEEDS 0: each task's own seed)
// Prints a line per task and a last line "N passed, M failed" (a plan not passing either check).

#include <cstdlib>
#include <iostream>
#include <string>

#include "execution/motion_check.h"
#include "execution/time_parameterization.h"
#include "planning/manipulation_planner.h"
#include "planning/task.h"
#include "planning/task_planner.h"

namespace {

using namespace cellplan;

struct Tally {
  int plans = 0, planned = 0, proved = 0, replayed = 0;
  long samples = 0;
};

// "" when the plan passes, else why not.
std::string check(const execution::MotionChecker& checker, const planning::Plan& plan, long* configurations) {
  try {
    *configurations +=
        static_cast<long>(execution::checkPlan(checker, plan, execution::timingLimits(checker.robot()), 0.05));
    return "";
  } catch (const std::exception& e) {
    return e.what();
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::cerr << "usage: replay_plans SEEDS TASK.json...\n";
    return 2;
  }
  const int seeds = std::atoi(argv[1]);
  Tally all;
  for (int t = 2; t < argc; ++t) {
    const planning::Task task = planning::readTask(argv[t]);
    Tally tally;
    for (int seed = seeds > 0 ? 1 : 0; seed <= seeds; ++seed) {
      const planning::TaskSetup setup = planning::setUpTask(task);
      planning::ManipulationOptions options = planning::manipulationOptions(task);
      if (seeds > 0) options.seed = static_cast<std::uint64_t>(seed);
      ++tally.plans;
      planning::ManipulationResult r = planning::planManipulation(setup.problem, options);
      if (!r.found) continue;
      ++tally.planned;
      planning::describeCell(setup, r.plan);
      execution::MotionChecker checker = execution::MotionChecker::forPlan(setup.robot, r.plan);
      long proof = 0;
      const std::string refused = check(checker, r.plan, &proof);
      if (refused.empty()) ++tally.proved;
      checker.replay_step = 1e-4;
      const std::string replay = check(checker, r.plan, &tally.samples);
      if (replay.empty()) ++tally.replayed;
      if (!refused.empty() || !replay.empty())
        std::cout << argv[t] << " seed " << options.seed << ": " << (refused.empty() ? "" : "refused: " + refused)
                  << (replay.empty() ? "" : " replay: " + replay) << "\n";
    }
    std::cout << task.name << ": " << tally.planned << "/" << tally.plans << " planned, " << tally.proved
              << " pass the motion check, " << tally.replayed << " pass the replay at 0.1 mm (" << tally.samples
              << " configurations)" << std::endl;
    all.plans += tally.plans, all.planned += tally.planned, all.proved += tally.proved;
    all.replayed += tally.replayed, all.samples += tally.samples;
  }
  const int failed = all.planned - std::min(all.proved, all.replayed);
  std::cout << "plans: " << all.planned << "/" << all.plans << " planned; " << all.proved << " pass the motion check, "
            << all.replayed << " the replay at 0.1 mm of the fastest point\n"
            << (all.planned - failed) << " passed, " << failed << " failed\n";
  return failed == 0 ? 0 : 1;
}
