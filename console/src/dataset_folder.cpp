#include "console/dataset_folder.h"

#include <algorithm>

#include "geometry/errors.h"
#include "perception/dataset_reader.h"

namespace cellplan::console {

namespace fs = std::filesystem;

namespace {

// What kind of recording a path is (perception's readers decide), or empty when it is none the
// folder offers.
std::string kindOf(const fs::path& p) {
  const perception::DatasetReader* reader = perception::datasetReaderFor(p);
  return reader && reader->offered(p) ? reader->kind() : "";
}

bool within(const fs::path& root, const fs::path& p) {
  const auto [r, _] = std::mismatch(root.begin(), root.end(), p.begin(), p.end());
  return r == root.end();
}

}  // namespace

DatasetFolder::DatasetFolder(const fs::path& root) {
  std::error_code ec;
  root_ = fs::canonical(root, ec);
  if (ec || !fs::is_directory(root_))
    throw geometry::InputError(root.string() + ": the datasets folder is not a folder");
}

std::vector<DatasetEntry> DatasetFolder::list() const {
  std::vector<DatasetEntry> out;
  const auto visit = [&](const fs::path& p) {
    const std::string kind = kindOf(p);
    if (kind.empty()) return false;
    std::error_code ec;
    const fs::path real = fs::canonical(p, ec);
    if (ec || !within(root_, real)) return true;  // a link out of the folder is not offered
    out.push_back({fs::relative(p, root_).generic_string(), kind});
    return true;
  };
  // The entries of a folder, hidden ones left out; a folder that cannot be read lists nothing
  // rather than failing the whole list.
  const auto entries = [](const fs::path& dir) {
    std::vector<fs::path> paths;
    std::error_code ec;
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
      if (it->path().filename().string().front() != '.') paths.push_back(it->path());
    return paths;
  };
  for (const fs::path& p : entries(root_)) {
    std::error_code ec;
    // A folder that is no recording itself may hold some (a folder of PCD files is one).
    if (visit(p) || !fs::is_directory(p, ec)) continue;
    for (const fs::path& f : entries(p)) visit(f);
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.name < b.name; });
  return out;
}

fs::path DatasetFolder::resolve(const std::string& name) const {
  const auto refuse = [&](const std::string& why) { return geometry::InputError("dataset '" + name + "': " + why); };
  if (name.empty() || name.size() > 512) throw refuse("a name of 1 to 512 characters is expected");
  if (name.find('\0') != std::string::npos || name.find('\\') != std::string::npos) throw refuse("not a plain name");
  const fs::path relative(name);
  if (relative.is_absolute() || relative.has_root_name() || relative.has_root_directory())
    throw refuse("absolute paths are refused: name a recording under the datasets folder");
  for (const auto& part : relative) {
    const std::string s = part.string();
    if (s.empty() || s == "." || s == ".." || s.front() == '.')
      throw refuse("'" + s + "' is refused: name a recording under the datasets folder");
  }
  std::error_code ec;
  const fs::path real = fs::canonical(root_ / relative, ec);
  if (ec) throw refuse("no such recording in the datasets folder");
  if (!within(root_, real)) throw refuse("it leads out of the datasets folder (a link)");
  if (kindOf(real).empty())
    throw refuse("not a recording (a TUM RGB-D folder, a PCD file or folder, a depth PNG, a ROS bag)");
  return real;
}

}  // namespace cellplan::console
