#include "geometry/file_io.h"

#include <fstream>
#include <sstream>

#include "geometry/errors.h"

namespace cellplan::geometry {

std::string readTextFile(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file.string() + ": cannot open file");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

void writeFileAtomically(const std::filesystem::path& file, const std::string& text) {
  const std::filesystem::path tmp = file.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    out << text;
    if (!out) {
      std::error_code ignored;
      std::filesystem::remove(tmp, ignored);
      throw InputError(file.string() + ": cannot write");
    }
  }
  std::filesystem::rename(tmp, file);
}

}  // namespace cellplan::geometry
