// `cellplan batch SOURCES... --out DIR [--jobs N] [--no-execute]`: the cell job (cell/cell_job.h)
// for every recording and task of the sources (batch_jobs.h), each in a process of its own
// forked from this one, so that the libraries (perceiving's module too) are loaded once for all
// of them and a crash or a hang is only that job's. This process only supervises, on one thread:
// it forks, waits, kills a job past its time limit, and keeps the summary.
//
// DIR/jobs/NAME/        a job's folder: what `run` writes (cell/, plan.json, trajectory.json,
//                       execution.log, graph.dot), job.out and job.err (its output), job.pid
//                       while it runs, and summary.json (cell/job_summary.h), written last and
//                       atomically: a job whose folder has it is complete and skipped next time.
// DIR/summary.jsonl     one line per job (job_summary.h), appended and flushed as each ends; a
//                       call starts it afresh with the complete jobs' lines.
// DIR/summary.html      the table and figures (batch_report.h), written at the end.
// Progress on stderr: a line when a job starts (with its pid) and one when it ends (done,
// failed, total, ETA). Exit 0 when every job is done, 1 when some failed, 2 for bad input.

#include "batch_command.h"

#include <algorithm>
#include <cmath>
#include <csignal>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <thread>

#include "batch_jobs.h"
#include "batch_report.h"
#include "cell/cell_job.h"
#include "cell/job_summary.h"
#include "cell_config.h"
#include "child_process.h"
#include "configuration_input.h"
#include "geometry/errors.h"
#include "geometry/file_io.h"
#include "geometry/input_checks.h"
#include "perception/perceive.h"
#include "planning/task.h"

namespace cellplan::app {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// A job's process is killed past this wall time and the job failed ("time limit N s").
constexpr double kJobTimeLimit = 600.0;

struct BatchInput {
  std::vector<std::string> sources;
  std::string out;
  int jobs = 0;  // 0: one per core
  bool no_execute = false;
  double time_limit = kJobTimeLimit;
  std::string task = defaultTaskPath();
  std::string config;  // cell.yaml: its task, tasks (by recording name), robot_at
  std::string robot_at;
  std::string object;  // --object: a perceived object moved in every recording
  double time_scale = 100.0;
  std::string unknown = "obstacle";
};

double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

std::string duration(double s) {
  std::ostringstream o;
  const long t = std::lround(s);
  if (t >= 60)
    o << t / 60 << "m" << std::setw(2) << std::setfill('0') << t % 60 << "s";
  else
    o << t << "s";
  return o.str();
}

// The last line of a file that says something; empty when there is none.
std::string lastLine(const fs::path& file) {
  std::ifstream in(file);
  std::string last;
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) last = line;
  return geometry::printable(last, 300);
}

// What runs in a job's process: the cell job into its folder, its summary.json last.
int runJob(const BatchJob& job, const BatchInput& in, const fs::path& folder) {
  const auto start = Clock::now();
  cell::CellJobRequest request;
  request.dataset = job.dataset;
  request.object = {in.robot_at, in.object, std::nullopt, false, {}, 1.0};
  request.perception.unknown_as_obstacle = in.unknown == "obstacle";
  if (!in.no_execute) {
    request.controller = cell::ControllerChoice{};
    request.controller->simulator = siblingProgram("hironx-sim");
    request.controller->time_scale = in.time_scale;
  }
  cell::CellJobResult result;
  try {
    request.task = planning::readTask(job.task);
    cell::CellJobEvents events;
    events.stage = [](cell::CellStage, const std::string& what) { std::cerr << what << std::endl; };
    events.note = [](const std::string& note) { std::cerr << "note: " << note << std::endl; };
    result = cell::runCellJob(request, folder, events);
  } catch (const geometry::InputError& e) {  // the task file changed since the batch read it
    result.exit = 2, result.reason = e.what();
  }
  request.task.source = job.task;  // the path the batch names it by (what a second call compares)
  const cell::JobSummary summary = cell::summarise(job.name, request, result, since(start));
  std::cout << (result.ok() ? "done" : result.reason) << std::endl;
  cell::writeJobSummary(folder / "summary.json", summary);
  return result.exit;
}

// A job's summary when its process left none: it crashed, was killed, or ran out of time.
cell::JobSummary withoutSummary(const BatchJob& job, int code, const std::string& why, double wall_s) {
  cell::JobSummary s;
  s.job = job.name, s.dataset = job.dataset.string(), s.task = job.task.string();
  s.exit = code, s.reason = why, s.wall_s = wall_s;
  return s;
}

// A complete job's summary, when its folder has one for the same inputs.
std::optional<cell::JobSummary> completed(const BatchJob& job, const fs::path& folder) {
  std::error_code ec;
  if (!fs::is_regular_file(folder / "summary.json", ec)) return std::nullopt;
  try {
    cell::JobSummary s = cell::readJobSummary(folder / "summary.json");
    if (s.job == job.name && s.task == job.task.string() && s.dataset == job.dataset.string()) return s;
  } catch (const geometry::InputError&) {
  }
  return std::nullopt;  // another job's or damaged: run again
}

class BatchRunner {
 public:
  BatchRunner(std::vector<BatchJob> jobs, const BatchInput& in, const fs::path& out)
      : jobs_(std::move(jobs)), in_(in), out_(out), summaries_(jobs_.size()) {}

  int run() {
    fs::create_directories(out_ / "jobs");
    std::vector<std::size_t> todo;
    std::string complete_lines;
    for (std::size_t i = 0; i < jobs_.size(); ++i) {
      if ((summaries_[i] = completed(jobs_[i], folderOf(i))))
        complete_lines += cell::toJsonLine(*summaries_[i]) + "\n";
      else
        todo.push_back(i);
    }
    // The summary afresh: the complete jobs' lines, then each job's as it ends.
    geometry::writeFileAtomically(out_ / "summary.jsonl", complete_lines);
    jsonl_.open(out_ / "summary.jsonl", std::ios::app);
    if (!jsonl_) throw geometry::InputError((out_ / "summary.jsonl").string() + ": cannot be written");
    const std::vector<int> cores = allowedCores();
    const std::size_t slots = in_.jobs > 0 ? static_cast<std::size_t>(in_.jobs) : cores.size();
    std::cerr << "batch: " << jobs_.size() << " jobs, " << jobs_.size() - todo.size() << " complete already (skipped), "
              << todo.size() << " to run, " << slots << " at a time\n";
    total_ = todo.size();
    started_ = Clock::now();
    std::vector<Slot> running(slots);
    for (std::size_t k = 0; k < slots; ++k) running[k].core = cores[k % cores.size()];
    std::size_t next = 0;
    while (finished_ < total_) {
      for (Slot& slot : running)
        if (!slot.child && next < todo.size()) start(slot, todo[next++]);
      std::this_thread::sleep_for(
          std::chrono::milliseconds(5));  // a job that ended waits this long at most for the next
      for (Slot& slot : running)
        if (slot.child) poll(slot);
    }
    jsonl_.close();
    std::vector<cell::JobSummary> all;
    std::size_t failed = 0;
    for (const auto& s : summaries_) all.push_back(*s), failed += s->exit != 0;
    geometry::writeFileAtomically(out_ / "summary.html",
                                  batchReportHtml(all, {since(started_), static_cast<int>(slots), total_}));
    std::cout << "batch: " << all.size() << " jobs, " << all.size() - failed << " done, " << failed << " failed; "
              << total_ << " run in " << std::fixed << std::setprecision(1) << since(started_) << " s\n"
              << "summary in " << (out_ / "summary.jsonl").string() << " and " << (out_ / "summary.html").string()
              << "\n";
    return failed == 0 ? 0 : 1;
  }

 private:
  struct Slot {
    int core = 0;
    std::size_t job = 0;
    std::unique_ptr<ChildProcess> child;
  };

  fs::path folderOf(std::size_t job) const { return out_ / "jobs" / jobs_[job].name; }

  void start(Slot& slot, std::size_t job) {
    const fs::path folder = folderOf(job);
    fs::remove_all(folder);  // what an unfinished run of it left
    fs::create_directories(folder);
    slot.job = job;
    slot.child = std::make_unique<ChildProcess>([&, job, folder] { return runJob(jobs_[job], in_, folder); },
                                                folder / "job.out", folder / "job.err", slot.core);
    geometry::writeFileAtomically(folder / "job.pid", std::to_string(slot.child->pid()) + "\n");
    std::cerr << "batch: start " << jobs_[job].name << " (pid " << slot.child->pid() << ")" << std::endl;
  }

  void poll(Slot& slot) {
    const BatchJob& job = jobs_[slot.job];
    const fs::path folder = folderOf(slot.job);
    std::optional<int> code = slot.child->poll();
    std::string why;
    if (!code) {
      if (slot.child->seconds() <= in_.time_limit) return;
      slot.child->kill();
      code = 128 + SIGKILL;
      std::ostringstream limit;
      limit << "time limit " << in_.time_limit << " s";
      why = limit.str();
    }
    std::optional<cell::JobSummary> summary = completed(job, folder);
    if (!summary) {
      if (why.empty()) {
        why = processEnd(*code) + " without a summary";
        const std::string said = lastLine(folder / "job.err");
        if (!said.empty()) why += ": " + said;
      }
      summary = withoutSummary(job, *code, why, slot.child->seconds());
    }
    std::error_code ec;
    fs::remove(folder / "job.pid", ec);
    slot.child.reset();
    summaries_[slot.job] = summary;
    jsonl_ << cell::toJsonLine(*summary) << std::endl;  // flushed: a batch killed now keeps it
    ++finished_;
    failed_ += summary->exit != 0;
    const double eta = since(started_) / static_cast<double>(finished_) * static_cast<double>(total_ - finished_);
    std::cerr << "batch: [" << finished_ << "/" << total_ << "] " << job.name << ": "
              << (summary->exit == 0 ? "done" : "exit " + std::to_string(summary->exit) + ", " + summary->reason)
              << " (" << std::fixed << std::setprecision(1) << summary->wall_s << " s); " << finished_ - failed_
              << " done, " << failed_ << " failed, ETA " << duration(eta) << std::endl;
  }

  std::vector<BatchJob> jobs_;
  const BatchInput& in_;
  fs::path out_;
  std::vector<std::optional<cell::JobSummary>> summaries_;
  std::ofstream jsonl_;
  std::size_t total_ = 0, finished_ = 0, failed_ = 0;
  Clock::time_point started_;
};

int batch(const BatchInput& in) {
  BatchTasks tasks{in.task, {}};
  BatchInput settings = in;
  if (!in.config.empty()) {
    const CellSettings cell = readCellSettings(in.config);
    if (cell.task) tasks.task = *cell.task;
    for (const auto& [name, file] : cell.tasks) tasks.by_recording[name] = file;
    if (cell.robot_at && settings.robot_at.empty()) settings.robot_at = *cell.robot_at;
  }
  std::vector<BatchJob> jobs = batchJobs(in.sources, tasks);
  // Perceiving's libraries (a module loaded on first use) loaded here, once, for every job forked.
  if (std::any_of(jobs.begin(), jobs.end(), [](const BatchJob& j) { return !j.dataset.empty(); })) {
    const auto t = Clock::now();
    perception::loadPerception();
    std::cerr << "batch: perceiving's module loaded in " << std::lround(since(t) * 1000) << " ms, once for every job\n";
  }
  // The output folder: a folder of its own (a previous batch's, to resume), never inside a source.
  const fs::path out = fs::absolute(in.out);
  std::error_code ec;
  if (fs::exists(out, ec) && !fs::is_directory(out, ec))
    throw geometry::InputError("--out " + in.out + ": not a folder");
  for (const std::string& source : in.sources) {
    const fs::path s = fs::weakly_canonical(fs::absolute(source)), o = fs::weakly_canonical(out);
    if (fs::is_directory(s, ec) && std::mismatch(s.begin(), s.end(), o.begin(), o.end()).first == s.end())
      throw geometry::InputError("--out " + in.out + ": inside the source " + source +
                                 " (a batch never writes into its inputs)");
  }
  return BatchRunner(std::move(jobs), settings, out).run();
}

}  // namespace

void addBatchCommand(CLI::App& app, int& exit_code) {
  auto in = std::make_shared<BatchInput>();
  CLI::App* cmd = app.add_subcommand(
      "batch",
      "The cell job (perceive, plan, execute) for many recordings and tasks, each in its own process; "
      "resumable; summary.jsonl and summary.html");
  cmd->add_option("SOURCES", in->sources, "recordings, task files, suites, or folders of them")->required();
  cmd->add_option("--out", in->out,
                  "the batch's folder (jobs/, summary.jsonl, summary.html); given again, complete jobs are skipped")
      ->required();
  cmd->add_option("--jobs", in->jobs, "jobs at a time (default: one per core)")->check(CLI::Range(1, 256));
  cmd->add_flag("--no-execute", in->no_execute, "perceive and plan only");
  cmd->add_option("--time-limit", in->time_limit, "s of wall time a job may take, then killed and failed")
      ->capture_default_str()
      ->check(finiteNumberIn(1, 86400));
  cmd->add_option("--task", in->task, "a recording's task (robot, object, its initial pose, the target)")
      ->capture_default_str();
  cmd->add_option("--config", in->config,
                  "cell.yaml: its task for recordings, tasks: the task of each recording by its name, robot_at")
      ->check(CLI::ExistingFile);
  cmd->add_option("--robot-at", in->robot_at,
                  "auto: for a recording without a camera pose, a virtual HiroNX at its largest table "
                  "moving the task's object between two free spots of it");
  cmd->add_option("--object", in->object,
                  "auto: in every recording, move the perceived object the robot can best grasp (0.5 kg assumed)");
  cmd->add_option("--time-scale", in->time_scale, "hironx-sim's speed-up")
      ->capture_default_str()
      ->check(finiteNumberIn(kTimeScaleRange));
  addUnknownOption(*cmd, in->unknown);
  cmd->callback([in, &exit_code] { exit_code = batch(*in); });
}

}  // namespace cellplan::app
