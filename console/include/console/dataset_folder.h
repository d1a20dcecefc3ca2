#pragma once
// The folder the console reads recordings from. Names come from the browser and are not
// trusted: a name is a relative path of plain components; "..", absolute paths, empty or
// hidden components, and anything that resolves (through links) outside the folder are refused.

#include <filesystem>
#include <string>
#include <vector>

namespace cellplan::console {

struct DatasetEntry {
  std::string name;  // relative to the folder, '/'-separated
  std::string kind;  // perception's reader's kind (dataset_reader.h): "tum", "pcd", "pcd-folder", "png", "bag"
};

class DatasetFolder {
 public:
  // Throws InputError when root is not a folder.
  explicit DatasetFolder(const std::filesystem::path& root);

  const std::filesystem::path& root() const { return root_; }
  // Recordings at most two levels down, by name.
  std::vector<DatasetEntry> list() const;
  // The recording's path; throws InputError (the name and why) for a name that is refused or absent.
  std::filesystem::path resolve(const std::string& name) const;

 private:
  std::filesystem::path root_;  // canonical
};

}  // namespace cellplan::console
