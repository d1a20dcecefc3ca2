#pragma once
// Checks of numbers that come from files and flags, shared by every reader: each throws an
// InputError that names the value, so bad input is exit 2 with the reason.

#include <cmath>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>

#include "geometry/errors.h"

namespace cellplan::geometry {

// Why x is not a finite number within [lo, hi] ("X is not a finite number in [lo, hi]"), or
// nothing when it is. A plain `x <= 0` test lets NaN through (every comparison with NaN is false).
inline std::optional<std::string> outOfRange(double x, double lo, double hi) {
  if (std::isfinite(x) && x >= lo && x <= hi) return std::nullopt;
  std::ostringstream s;
  s << x << " is not a finite number in [" << lo << ", " << hi << "]";
  return s.str();
}

// x itself when it is finite and within [lo, hi]; else InputError "what: X is not a finite number
// in [lo, hi]".
inline double finiteIn(double x, double lo, double hi, const std::string& what) {
  if (const auto why = outOfRange(x, lo, hi)) throw InputError(what + ": " + *why);
  return x;
}

struct NumberRange {
  double lo, hi;
};
inline double finiteIn(double x, NumberRange range, const std::string& what) {
  return finiteIn(x, range.lo, range.hi, what);
}

// Text from an input file made fit for a message: bytes outside printable ASCII as \xNN, at most
// `limit` characters. Parsers quote what they choke on, and a message with invalid UTF-8 cannot
// go into the console's JSON answers.
inline std::string printable(std::string_view text, std::size_t limit = 200) {
  static const char* kHex = "0123456789abcdef";
  std::string out;
  for (const char c : text.substr(0, limit)) {
    const auto b = static_cast<unsigned char>(c);
    if (b >= 0x20 && b < 0x7f)
      out += c;
    else
      out += std::string("\\x") + kHex[b >> 4] + kHex[b & 15];
  }
  if (text.size() > limit) out += "...";
  return out;
}

// Coordinates in the cell (metres): a robot cell is a few metres across, so |x| beyond this is a
// unit mistake or a corrupt file (corners of 1e300 made the planner run for minutes).
constexpr double kCellScale = 100.0;

}  // namespace cellplan::geometry
