#include "text_listing.h"

#include <fstream>
#include <sstream>

#include "geometry/errors.h"
#include "geometry/file_io.h"

namespace cellplan::perception {

std::vector<ListLine> readListing(const std::filesystem::path& file) {
  geometry::checkInputFile(file, 64u << 20);
  std::ifstream in(file);
  if (!in) throw geometry::InputError(file.string() + ": cannot be read");
  std::vector<ListLine> lines;
  std::string text;
  int number = 0;
  while (std::getline(in, text)) {
    ++number;
    const auto start = text.find_first_not_of(" \t\r");
    if (start == std::string::npos || text[start] == '#') continue;
    std::istringstream s(text);
    ListLine l{number, {}};
    std::string f;
    while (s >> f) l.fields.push_back(f);
    lines.push_back(std::move(l));
  }
  return lines;
}

std::string at(const std::filesystem::path& file, int line) { return file.string() + ":" + std::to_string(line); }

double toNumber(const std::string& text, const std::filesystem::path& file, int line) {
  try {
    std::size_t used = 0;
    const double x = std::stod(text, &used);
    if (used == text.size() && std::isfinite(x)) return x;
  } catch (const std::exception&) {
  }
  throw geometry::InputError(at(file, line) + ": '" + text + "' is not a finite number");
}

}  // namespace cellplan::perception
