#include "batch_jobs.h"

#include <algorithm>
#include <cstdint>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "geometry/errors.h"
#include "geometry/file_io.h"
#include "perception/dataset_reader.h"
#include "planning/task.h"

namespace cellplan::app {

namespace fs = std::filesystem;
using geometry::InputError;

namespace {

// A recording as a folder browser offers it (perception's readers decide, dataset_reader.h).
bool isRecording(const fs::path& p) {
  const perception::DatasetReader* reader = perception::datasetReaderFor(p);
  return reader && reader->offered(p);
}

bool isJsonFile(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec) && p.extension() == ".json";
}

// Whether a JSON file in a folder says it is a task; a task that says so is then read in full.
bool saysTask(const fs::path& p) {
  try {
    return nlohmann::json::parse(geometry::readJsonText(p)).value("format", "") == "cellplan.task";
  } catch (const nlohmann::json::exception&) {
    return false;  // not JSON at all: not a task, passed over
  }
}

std::vector<fs::path> entries(const fs::path& dir) {
  std::vector<fs::path> paths;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
    if (it->path().filename().string().front() != '.') paths.push_back(it->path());
  if (ec) throw InputError(dir.string() + ": the folder cannot be read (" + ec.message() + ")");
  std::sort(paths.begin(), paths.end());
  return paths;
}

// FNV-1a: a short, stable name part that tells jobs of the same name apart.
std::string hashOf(const std::string& text) {
  std::uint64_t h = 1469598103934665603ull;
  for (const unsigned char c : text) h = (h ^ c) * 1099511628211ull;
  std::ostringstream s;
  s << std::hex << std::setw(8) << std::setfill('0') << (h & 0xffffffffu);
  return s.str();
}

class JobList {
 public:
  explicit JobList(const BatchTasks& tasks) : tasks_(tasks) {}

  void addSource(const fs::path& source) {
    std::error_code ec;
    if (!fs::exists(source, ec)) throw InputError(source.string() + ": no such file or folder");
    const std::size_t before = jobs_.size();
    if (isRecording(source)) {
      addRecording(source);
    } else if (isJsonFile(source)) {
      addTask(source);
    } else if (fs::is_directory(source, ec)) {
      addFolder(source, 1);
      if (jobs_.size() == before)
        throw InputError(source.string() + ": no recordings or tasks in it (nor in its folders)");
    } else {
      throw InputError(source.string() + ": neither a recording (TUM folder, PCD, depth PNG, bag) nor a task file");
    }
  }

  std::vector<BatchJob> jobs() && { return std::move(jobs_); }

 private:
  void addFolder(const fs::path& dir, int depth) {
    std::error_code ec;
    if (fs::is_directory(dir / "tasks", ec)) {  // a suite: its tasks
      for (const fs::path& p : entries(dir / "tasks"))
        if (isJsonFile(p)) addTask(p);
      return;
    }
    for (const fs::path& p : entries(dir)) {
      if (isRecording(p))
        addRecording(p);
      else if (isJsonFile(p) && saysTask(p))
        addTask(p);
      else if (depth > 0 && fs::is_directory(p, ec))
        addFolder(p, depth - 1);
    }
  }

  void addRecording(const fs::path& recording) {
    const std::string name = recording.filename().string();
    auto named = tasks_.by_recording.find(name);
    if (named == tasks_.by_recording.end()) named = tasks_.by_recording.find(recording.stem().string());
    add(recording.stem().string(), recording, named != tasks_.by_recording.end() ? named->second : tasks_.task);
  }

  void addTask(const fs::path& task) { add(task.stem().string(), {}, task); }

  void add(const std::string& stem, const fs::path& dataset, const fs::path& task) {
    const fs::path d = dataset.empty() ? fs::path() : fs::weakly_canonical(fs::absolute(dataset));
    const fs::path t = fs::weakly_canonical(fs::absolute(task));
    if (!checked_.count(t)) planning::readTask(t), checked_.insert(t);  // a bad task refused before any job runs
    const std::string name = stem + "-" + hashOf(d.string() + "\n" + t.string());
    if (!names_.insert(name).second) return;  // given twice: one job
    jobs_.push_back({name, d, t});
  }

  const BatchTasks& tasks_;
  std::vector<BatchJob> jobs_;
  std::set<std::string> names_;
  std::set<fs::path> checked_;
};

}  // namespace

std::vector<BatchJob> batchJobs(const std::vector<std::string>& sources, const BatchTasks& tasks) {
  if (sources.empty()) throw InputError("no sources: give recordings, task files or folders of them");
  JobList list(tasks);
  for (const std::string& s : sources) list.addSource(s);
  return std::move(list).jobs();
}

}  // namespace cellplan::app
