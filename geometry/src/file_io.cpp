#include "geometry/file_io.h"

#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <sstream>

#include "geometry/errors.h"

namespace cellplan::geometry {

namespace fs = std::filesystem;

namespace {

// "DIR/" and "." name the folder itself: absolute, normalised, no trailing separator.
fs::path folderPath(const fs::path& dir) {
  fs::path p = fs::absolute(dir).lexically_normal();
  if (p.filename().empty() && p.has_parent_path() && p != p.root_path()) p = p.parent_path();
  return p;
}

}  // namespace

std::string readTextFile(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file.string() + ": cannot open file");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

void writeFileAtomically(const fs::path& file, const std::string& text) {
  std::error_code ec;
  if (fs::is_directory(file, ec)) throw InputError(file.string() + ": is a folder, not a file to write");
  const fs::path tmp = file.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    out << text;
    out.close();
    if (!out) {
      fs::remove(tmp, ec);
      throw InputError(file.string() + ": cannot write");
    }
  }
  fs::rename(tmp, file, ec);
  if (ec) {
    std::error_code ignored;
    fs::remove(tmp, ignored);
    throw InputError(file.string() + ": cannot write (" + ec.message() + ")");
  }
}

void checkJsonDepth(std::string_view text, const std::string& where) {
  int depth = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\')
        ++i;  // the escaped character cannot end the string
      else if (c == '"')
        in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > kMaxJsonDepth) {
        throw InputError(where + ": JSON nested more than " + std::to_string(kMaxJsonDepth) + " levels deep (at byte " +
                         std::to_string(i) + ")");
      }
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
}

void checkInputFile(const fs::path& file, std::uintmax_t max_bytes) {
  std::error_code ec;
  if (!fs::exists(file, ec)) throw InputError(file.string() + ": no such file");
  if (!fs::is_regular_file(file, ec)) throw InputError(file.string() + ": not a regular file");
  const std::uintmax_t size = fs::file_size(file, ec);
  if (ec) throw InputError(file.string() + ": cannot read (" + ec.message() + ")");
  if (size > max_bytes) {
    throw InputError(file.string() + ": " + std::to_string(size) + " bytes, more than the " +
                     std::to_string(max_bytes) + " this input may have");
  }
}

std::string readJsonText(const fs::path& file) {
  checkInputFile(file, kMaxJsonBytes);
  std::string text = readTextFile(file);
  checkJsonDepth(text, file.string());
  return text;
}

fs::path checkOutputFolder(const fs::path& dir, bool force, const std::string& flag) {
  if (dir.empty()) throw InputError(flag + ": no folder given");
  const fs::path target = folderPath(dir);
  const std::string named = flag + " " + dir.string();
  std::error_code ec;
  const fs::path cwd = fs::current_path(ec);
  if (!ec) {
    const auto [t, c] = std::mismatch(target.begin(), target.end(), cwd.begin(), cwd.end());
    if (t == target.end())
      throw InputError(named + ": is or holds the current folder; name a folder to write, e.g. -o out");
  }
  if (!fs::exists(target, ec)) {
    if (fs::exists(target.parent_path(), ec) && !fs::is_directory(target.parent_path(), ec))
      throw InputError(named + ": " + target.parent_path().string() + " is not a folder");
    return target;
  }
  if (!fs::is_directory(target, ec)) throw InputError(named + ": is a file, not a folder");
  if (!force && !fs::is_empty(target, ec))
    throw InputError(named + ": the folder is not empty (give --force to replace it whole)");
  return target;
}

namespace {

// ".NAME.KIND-PID" beside t. Appended piece by piece: GCC 12 warns (-Wrestrict, a false
// positive) on "." + std::string.
fs::path hiddenSibling(const fs::path& t, const char* kind) {
  std::string name = ".";
  name += t.filename().string();
  name += kind;
  name += std::to_string(::getpid());
  return t.parent_path() / name;
}

}  // namespace

fs::path temporarySibling(const fs::path& target) {
  const fs::path tmp = hiddenSibling(folderPath(target), ".tmp-");
  std::error_code ec;
  fs::remove_all(tmp, ec);
  return tmp;
}

void replaceFolder(const fs::path& complete, const fs::path& target) {
  const fs::path t = folderPath(target);
  const fs::path old = hiddenSibling(t, ".old-");
  std::error_code ec;
  fs::remove_all(old, ec);
  if (fs::exists(t, ec)) {
    fs::rename(t, old, ec);
    if (ec) throw InputError(t.string() + ": cannot replace it (" + ec.message() + ")");
  }
  fs::rename(complete, t, ec);
  if (ec) {
    std::error_code ignored;
    fs::rename(old, t, ignored);  // the old output back where it was
    throw InputError(t.string() + ": cannot write it (" + ec.message() + ")");
  }
  fs::remove_all(old, ec);
}

void checkOutputFile(const fs::path& file, const std::string& flag) {
  const std::string named = flag + " " + file.string();
  if (file.empty()) throw InputError(flag + ": no file given");
  std::error_code ec;
  if (!file.has_filename() || fs::is_directory(file, ec))
    throw InputError(named + ": is a folder, not a file to write");
  const fs::path parent = fs::absolute(file).parent_path();
  if (!fs::is_directory(parent, ec)) throw InputError(named + ": the folder " + parent.string() + " does not exist");
}

}  // namespace cellplan::geometry
