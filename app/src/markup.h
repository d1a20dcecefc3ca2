#pragma once
// Text from outside (a joint's name, a stage's figures, a file name) in HTML and SVG: as text and
// as a quoted attribute value.
#include <string>

namespace cellplan::app {

inline std::string escapedMarkup(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    if (c == '<')
      out += "&lt;";
    else if (c == '>')
      out += "&gt;";
    else if (c == '&')
      out += "&amp;";
    else if (c == '"')
      out += "&quot;";
    else
      out += c;
  }
  return out;
}

}  // namespace cellplan::app
