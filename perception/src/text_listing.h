#pragma once
// TUM-style text listings (depth.txt, groundtruth.txt, poses.txt, joint_states.txt): lines of
// whitespace-separated fields, '#' comments and blank lines skipped. The dataset readers share
// these, so that every listing is read, numbered and refused the same way.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iterator>
#include <string>
#include <vector>

namespace cellplan::perception {

struct ListLine {
  int line = 0;  // 1-based, for messages
  std::vector<std::string> fields;
};

// Throws InputError for a file that is not a regular file of at most 64 MB (a listing has a line
// per frame or sample: a few MB for an hour at 100 Hz).
std::vector<ListLine> readListing(const std::filesystem::path& file);

// "FILE:LINE", where a message points.
std::string at(const std::filesystem::path& file, int line);

// The field as a finite number; throws InputError "FILE:LINE: 'TEXT' is not a finite number".
double toNumber(const std::string& text, const std::filesystem::path& file, int line);

// The element of a time-ordered list nearest `t` (by its `timestamp`), or nullptr when none lies
// within `window` seconds: how a depth frame is associated with a pose or a joint state, as TUM's
// associate.py does.
template <typename Stamped>
const Stamped* nearestInTime(const std::vector<Stamped>& list, double t, double window) {
  auto it = std::lower_bound(list.begin(), list.end(), t, [](const Stamped& s, double x) { return s.timestamp < x; });
  const Stamped* best = nullptr;
  if (it != list.end()) best = &*it;
  if (it != list.begin() && (!best || t - std::prev(it)->timestamp < best->timestamp - t)) best = &*std::prev(it);
  return best && std::abs(best->timestamp - t) <= window ? best : nullptr;
}

}  // namespace cellplan::perception
