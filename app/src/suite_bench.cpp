#include "suite_bench.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <optional>
#include <regex>
#include <thread>

#include "child_process.h"
#include "configuration_input.h"
#include "geometry/errors.h"
#include "geometry/file_io.h"
#include "planning/task.h"
#include "suite_summary.h"

namespace cellplan::app {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using geometry::InputError;
using nlohmann::json;

double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// One task of the suite: its file and what its "suite" block says it tests (none: a feasible task).
struct SuiteTask {
  fs::path file;
  SuiteTaskRun run;
};

SuiteTask readSuiteTask(const fs::path& file) {
  SuiteTask t{file, {}};
  t.run.name = planning::readTask(file).name;  // the whole task checked before any process runs
  const json suite = json::parse(geometry::readJsonText(file)).value("suite", json::object());
  try {
    const std::string expect = suite.value("expect", "feasible");
    if (expect != "feasible" && expect != "infeasible")
      throw InputError("suite.expect '" + expect + "': expected feasible or infeasible");
    t.run.expect_feasible = expect == "feasible";
    t.run.needs = suite.value("needs", std::vector<std::string>{});
  } catch (const json::exception& e) {
    throw InputError(file.string() + ": suite: " + geometry::printable(e.what()));
  } catch (const InputError& e) {
    throw InputError(file.string() + ": " + e.what());
  }
  return t;
}

std::vector<SuiteTask> readSuite(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw InputError("--suite " + dir.string() + ": not a folder");
  const fs::path folder = dir / "tasks";
  if (!fs::is_directory(folder, ec)) throw InputError("--suite " + dir.string() + ": no tasks/ folder in it");
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(folder)) {
    const std::string name = entry.path().filename().string();
    if (entry.is_regular_file() && entry.path().extension() == ".json" && name.front() != '.')
      files.push_back(entry.path());
  }
  if (files.empty()) throw InputError("--suite " + dir.string() + ": no tasks (tasks/*.json) in it");
  std::sort(files.begin(), files.end());
  std::vector<SuiteTask> tasks;
  for (const fs::path& f : files) tasks.push_back(readSuiteTask(f));
  return tasks;
}

std::vector<std::string> lines(const fs::path& file) {
  std::ifstream in(file);
  std::vector<std::string> out;
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

// The first line starting with one of the prefixes, else the last line; empty when there is none.
std::string lineWith(const std::vector<std::string>& text, const std::vector<std::string>& prefixes) {
  for (const std::string& l : text)
    for (const std::string& p : prefixes)
      if (l.rfind(p, 0) == 0) return l;
  return text.empty() ? "" : text.back();
}

// What `cellplan plan` said: its planning time, the plan's style and re-grasps, or why not.
void readPlanOutput(const fs::path& out, const fs::path& err, int code, SuiteTaskRun& run) {
  static const std::regex planned(R"(^plan: style (\S+), (\d+) re-grasp)");
  const auto said = lines(out);
  for (const std::string& l : said) {
    std::smatch m;
    if (l.rfind("planning: ", 0) == 0) run.seconds = std::stod(l.substr(10));
    if (std::regex_search(l, m, planned)) run.style = m[1], run.regrasps = std::stoi(m[2]);
    if (l.rfind("no plan: ", 0) == 0) run.reason = l;
  }
  if (code == 0 || (code == 1 && !run.reason.empty())) return;
  const std::string why = lineWith(lines(err), {"error: ", "internal error: "});
  if (code == 2)
    run.reason = "bad input: " + why;
  else if (code == 127 || code > 128)
    run.reason = processEnd(code);
  else
    run.reason = processEnd(code) + ": " + why;
}

// One job: a task's plan, then its dry run, on one core.
struct Job {
  std::size_t task = 0;
  int core = 0;
  fs::path work;  // the task's own temporary folder
  bool dry_run = false;
  std::optional<ChildProcess> child;
};

class SuiteRunner {
 public:
  SuiteRunner(std::vector<SuiteTask> tasks, const SuiteBenchInput& in, const fs::path& work)
      : tasks_(std::move(tasks)), in_(in), work_(work), self_(siblingProgram("cellplan")), started_(Clock::now()) {}

  std::vector<SuiteTaskRun> run(const std::vector<int>& cores) {
    std::vector<Job> jobs(cores.size());
    for (std::size_t k = 0; k < jobs.size(); ++k) jobs[k].core = cores[k];
    std::size_t next = 0;
    while (finished_ < tasks_.size()) {
      for (Job& job : jobs)
        if (!job.child && next < tasks_.size()) startPlan(job, next++);
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      for (Job& job : jobs)
        if (job.child) poll(job);
    }
    std::vector<SuiteTaskRun> runs;
    for (const SuiteTask& t : tasks_) runs.push_back(t.run);
    return runs;
  }

 private:
  void startPlan(Job& job, std::size_t task) {
    job.task = task;
    job.dry_run = false;
    job.work = work_ / std::to_string(task);
    fs::create_directories(job.work);
    job.child.emplace(execBody({self_, "plan", tasks_[task].file.string(), "-o", (job.work / "plan.json").string()}),
                      job.work / "plan.out", job.work / "plan.err", job.core);
  }

  void poll(Job& job) {
    SuiteTaskRun& run = tasks_[job.task].run;
    const std::optional<int> code = job.child->poll();
    if (!code) {
      if (job.child->seconds() <= in_.time_limit) return;
      job.child->kill();
      if (!job.dry_run) run.plan_exit = -1, run.timed_out = true, run.wall_seconds = run.seconds = job.child->seconds();
      run.reason = job.dry_run ? "dry run: timeout" : "timeout";
      return done(job);
    }
    if (job.dry_run) {
      run.dry_run_ok = *code == 0;
      if (*code != 0)
        run.reason =
            "dry run: " + lineWith(lines(job.work / "execute.err"), {"refused: ", "execution stopped", "error: "});
      return done(job);
    }
    run.plan_exit = *code;
    run.wall_seconds = run.seconds = job.child->seconds();
    readPlanOutput(job.work / "plan.out", job.work / "plan.err", *code, run);
    if (*code != 0) return done(job);
    job.dry_run = true;
    job.child.emplace(execBody({self_, "execute", (job.work / "plan.json").string(), "--dry-run"}),
                      job.work / "execute.out", job.work / "execute.err", job.core);
  }

  void done(Job& job) {
    job.child.reset();
    fs::remove_all(job.work);
    const SuiteTaskRun& r = tasks_[job.task].run;
    const bool ok = r.expect_feasible ? r.succeeded() : r.plan_exit == 1 && !r.reason.empty();
    failed_ += !ok;
    ++finished_;
    const double eta =
        since(started_) / static_cast<double>(finished_) * static_cast<double>(tasks_.size() - finished_);
    std::cerr << "[" << finished_ << "/" << tasks_.size() << "] " << r.name << ": "
              << (r.solved() ? "style " + r.style + ", " + std::to_string(r.regrasps) + " re-grasp(s)" : r.reason)
              << (r.solved() && !r.succeeded() ? "; " + r.reason : "") << std::fixed << std::setprecision(2) << " ("
              << r.seconds << " s" << (ok ? "" : ", not as expected") << "); " << failed_ << " failed, ETA "
              << std::setprecision(0) << eta << " s\n";
  }

  std::vector<SuiteTask> tasks_;
  const SuiteBenchInput& in_;
  fs::path work_;
  std::string self_;
  Clock::time_point started_;
  std::size_t finished_ = 0, failed_ = 0;
};

// The output file: a file in an existing folder, and not in the suite (the dataset is never written).
void checkOutput(const fs::path& out, const fs::path& suite) {
  geometry::checkOutputFile(out, "--out");
  const fs::path o = fs::weakly_canonical(fs::absolute(out)), s = fs::weakly_canonical(fs::absolute(suite));
  if (std::mismatch(s.begin(), s.end(), o.begin(), o.end()).first == s.end())
    throw InputError("--out " + out.string() + ": inside the suite folder (the bench never writes into a dataset)");
}

}  // namespace

int benchSuite(const SuiteBenchInput& in) {
  std::vector<SuiteTask> tasks = readSuite(in.suite);
  checkOutput(in.out, in.suite);
  std::vector<int> cores = allowedCores();
  const std::size_t jobs = in.jobs > 0 ? static_cast<std::size_t>(in.jobs) : cores.size();
  if (jobs > cores.size())
    std::cerr << "note: " << jobs << " jobs on " << cores.size()
              << " cores: the planning times are not one-core figures\n";
  std::vector<int> slots;
  for (std::size_t k = 0; k < jobs; ++k) slots.push_back(cores[k % cores.size()]);
  const std::size_t n = tasks.size();
  std::cerr << "bench: " << n << " tasks of " << in.suite << ", " << jobs << " at a time\n";

  const fs::path work = fs::temp_directory_path() / ("cellplan-suite-" + std::to_string(::getpid()));
  fs::remove_all(work);
  const auto started = Clock::now();
  std::vector<SuiteTaskRun> runs;
  try {
    runs = SuiteRunner(std::move(tasks), in, work).run(slots);
  } catch (...) {
    fs::remove_all(work);
    throw;
  }
  fs::remove_all(work);
  json summary = summariseSuite(runs);
  summary["run"] = {{"suite", in.suite},
                    {"jobs", jobs},
                    {"cores", slots},
                    {"time_limit_s", in.time_limit},
                    {"wall_seconds", since(started)}};
  printSuiteSummary(summary, std::cout);
  geometry::writeFileAtomically(in.out, summary.dump(1) + "\n");
  std::cout << "written to " << in.out << "\n";
  return 0;
}

}  // namespace cellplan::app
