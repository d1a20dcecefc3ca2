// The console's datasets folder: it offers what perception's readers recognise (dataset_reader.h),
// bags as folders and files, and resolves only names inside it.
#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>

#include "console/dataset_folder.h"
#include "geometry/errors.h"

namespace cellplan {
namespace {

namespace fs = std::filesystem;

TEST(DatasetFolder, ListsEveryKindOfRecordingTheReadersRecogniseBagsToo) {
  const fs::path root = fs::temp_directory_path() / ("cellplan_dataset_folder_" + std::to_string(::getpid()));
  fs::remove_all(root);
  const auto touch = [&](const fs::path& relative) {
    fs::create_directories((root / relative).parent_path());
    std::ofstream(root / relative) << "x";
  };
  touch("tum/depth.txt");
  touch("posed_pcds/poses.txt");
  touch("posed_pcds/a.pcd");
  touch("loose_pcds/b.pcd");  // no poses.txt: its files are recordings each
  touch("frame.png");
  touch("real_cell.bag");
  touch("bags/monday.bag");
  touch("notes.txt");
  touch(".hidden.bag");
  const console::DatasetFolder folder(root);
  std::vector<std::string> listed;
  for (const console::DatasetEntry& e : folder.list()) listed.push_back(e.name + " " + e.kind);
  EXPECT_EQ(listed, (std::vector<std::string>{"bags/monday.bag bag", "frame.png png", "loose_pcds/b.pcd pcd",
                                              "posed_pcds pcd-folder", "real_cell.bag bag", "tum tum"}));
  EXPECT_EQ(folder.resolve("bags/monday.bag"), fs::canonical(root / "bags/monday.bag"));
  EXPECT_THROW(folder.resolve("notes.txt"), geometry::InputError);
  EXPECT_THROW(folder.resolve("../real_cell.bag"), geometry::InputError);
  fs::remove_all(root);
}

}  // namespace
}  // namespace cellplan
