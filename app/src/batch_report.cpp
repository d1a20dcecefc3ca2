#include "batch_report.h"

#include <algorithm>
#include <iomanip>
#include <map>
#include <sstream>

namespace cellplan::app {

namespace {

std::string escaped(const std::string& text) {
  std::string out;
  for (const char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string fixed(double x, int digits) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << x;
  return s.str();
}

// What a job's figures count it as: its plan's style when it succeeded, else its exit.
std::string outcome(const cell::JobSummary& j) {
  if (j.exit == 0) return j.style.value_or("done");
  return "failed (exit " + std::to_string(j.exit) + ")";
}

const char* const kStageColours[] = {"#4e79a7", "#f28e2b", "#59a14f"};  // perception, planning, execution

// One bar per job, its stages stacked, on one time axis.
std::string stageTimesSvg(const std::vector<cell::JobSummary>& jobs) {
  const int row = 16, label = 400, width = 560;  // a suite task's name is some 50 characters
  double longest = 1e-9;
  for (const auto& j : jobs) longest = std::max(longest, j.perception_s + j.planning_s + j.execution_s);
  const int height = row * static_cast<int>(jobs.size()) + 30;
  std::ostringstream s;
  s << "<svg xmlns='http://www.w3.org/2000/svg' width='" << label + width + 60 << "' height='" << height
    << "' font-family='sans-serif' font-size='11'>\n";
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    const auto& j = jobs[i];
    const int y = static_cast<int>(i) * row;
    s << "<text x='" << label - 6 << "' y='" << y + 12 << "' text-anchor='end'>" << escaped(j.job) << "</text>";
    double x = label;
    const double stages[] = {j.perception_s, j.planning_s, j.execution_s};
    for (int k = 0; k < 3; ++k) {
      const double w = stages[k] / longest * width;
      s << "<rect x='" << fixed(x, 1) << "' y='" << y + 2 << "' width='" << fixed(w, 1) << "' height='" << row - 4
        << "' fill='" << kStageColours[k] << "'/>";
      x += w;
    }
    if (j.exit != 0)
      s << "<text x='" << fixed(x + 4, 1) << "' y='" << y + 12 << "' fill='#c00'>exit " << j.exit << "</text>";
    s << "\n";
  }
  const int axis = row * static_cast<int>(jobs.size()) + 14;
  s << "<text x='" << label << "' y='" << axis << "'>0 s</text><text x='" << label + width << "' y='" << axis
    << "' text-anchor='end'>" << fixed(longest, 1) << " s</text>\n";
  const char* const names[] = {"perception", "planning", "execution"};
  for (int k = 0; k < 3; ++k)
    s << "<rect x='" << label + 120 * k + 60 << "' y='" << axis + 4 << "' width='10' height='10' fill='"
      << kStageColours[k] << "'/><text x='" << label + 120 * k + 74 << "' y='" << axis + 13 << "'>" << names[k]
      << "</text>";
  s << "\n</svg>";
  return s.str();
}

std::string outcomeCountsSvg(const std::vector<cell::JobSummary>& jobs) {
  std::map<std::string, int> counts;
  for (const auto& j : jobs) ++counts[outcome(j)];
  int most = 1;
  for (const auto& [_, n] : counts) most = std::max(most, n);
  const int row = 20, label = 180, width = 400;
  std::ostringstream s;
  s << "<svg xmlns='http://www.w3.org/2000/svg' width='" << label + width + 60 << "' height='"
    << row * static_cast<int>(counts.size()) + 4 << "' font-family='sans-serif' font-size='12'>\n";
  int y = 0;
  for (const auto& [name, n] : counts) {
    const double w = static_cast<double>(n) / most * width;
    const bool failed = name.rfind("failed", 0) == 0;
    s << "<text x='" << label - 6 << "' y='" << y + 14 << "' text-anchor='end'>" << escaped(name) << "</text><rect x='"
      << label << "' y='" << y + 3 << "' width='" << fixed(w, 1) << "' height='" << row - 6 << "' fill='"
      << (failed ? "#e15759" : "#76b7b2") << "'/><text x='" << fixed(label + w + 4, 1) << "' y='" << y + 14 << "'>" << n
      << "</text>\n";
    y += row;
  }
  s << "</svg>";
  return s.str();
}

std::string optionalCell(const std::optional<double>& v, int digits) { return v ? fixed(*v, digits) : ""; }

}  // namespace

std::string batchReportHtml(const std::vector<cell::JobSummary>& jobs, const BatchFigures& figures) {
  std::size_t failed = 0;
  for (const auto& j : jobs) failed += j.exit != 0;
  std::ostringstream s;
  s << "<!DOCTYPE html>\n<html><head><meta charset='utf-8'><title>cellplan batch</title><style>"
       "body{font-family:sans-serif;margin:1.5em}table{border-collapse:collapse;font-size:12px}"
       "td,th{border:1px solid #ccc;padding:2px 6px;text-align:left}td.n{text-align:right}tr.failed{background:#fde8e8}"
       "</style></head><body>\n<h1>cellplan batch</h1>\n<p>"
    << jobs.size() << " jobs, " << jobs.size() - failed << " done, " << failed << " failed; this call ran "
    << figures.run << " of them, " << figures.slots << " at a time, in " << fixed(figures.wall_s, 1) << " s.</p>\n"
    << "<h2>Seconds per stage</h2>\n"
    << stageTimesSvg(jobs) << "\n<h2>Styles and failures</h2>\n"
    << outcomeCountsSvg(jobs)
    << "\n<h2>Jobs</h2>\n<table><tr><th>job</th><th>recording</th><th>task</th><th>exit</th><th>reason</th>"
       "<th>perception s</th><th>planning s</th><th>execution s</th><th>style</th><th>re-grasps</th>"
       "<th>placement error mm</th><th>deg</th><th>measured by</th></tr>\n";
  for (const auto& j : jobs) {
    s << "<tr" << (j.exit != 0 ? " class='failed'" : "") << "><td>" << escaped(j.job) << "</td><td>"
      << escaped(j.dataset) << "</td><td>" << escaped(j.task) << "</td><td class='n'>" << j.exit << "</td><td>"
      << escaped(j.reason) << "</td><td class='n'>" << fixed(j.perception_s, 2) << "</td><td class='n'>"
      << fixed(j.planning_s, 2) << "</td><td class='n'>" << fixed(j.execution_s, 2) << "</td><td>"
      << escaped(j.style.value_or("")) << "</td><td class='n'>" << (j.regrasps ? std::to_string(*j.regrasps) : "")
      << "</td><td class='n'>" << optionalCell(j.placement_error_mm, 1) << "</td><td class='n'>"
      << optionalCell(j.placement_error_deg, 1) << "</td><td>" << escaped(j.placement_measured_by.value_or(""))
      << "</td></tr>\n";
  }
  s << "</table>\n</body></html>\n";
  return s.str();
}

}  // namespace cellplan::app
