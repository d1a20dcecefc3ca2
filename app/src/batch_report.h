#pragma once
// summary.html of `cellplan batch`: one self-contained page (no script, no file beside it) with a
// table of the jobs (inputs, exit, reason, stage times, style, re-grasps, placement error) and
// two SVG figures: each job's seconds per stage, and how many plans of each style (and failures
// by exit) there were.

#include <string>
#include <vector>

#include "cell/job_summary.h"

namespace cellplan::app {

struct BatchFigures {
  double wall_s = 0;    // this call's
  int slots = 1;        // jobs at a time
  std::size_t run = 0;  // jobs this call ran (the others were complete)
};

std::string batchReportHtml(const std::vector<cell::JobSummary>& jobs, const BatchFigures& figures);

}  // namespace cellplan::app
