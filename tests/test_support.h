#pragma once
// Paths and shared fixtures of the tests.

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <random>
#include <string>

#include "geometry/robot_loader.h"
#include "test_paths.h"

namespace cellplan::test {

// A fuzz campaign's seed: CELLPLAN_FUZZ_SEED's number, one from the clock for "random"
// (scripts/fuzz.sh), else `fixed`, so that CTest (and CI) repeats the same inputs.
inline std::uint64_t fuzzSeed(std::uint64_t fixed) {
  const char* v = std::getenv("CELLPLAN_FUZZ_SEED");
  if (v == nullptr) return fixed;
  if (std::string(v) == "random") return std::random_device{}();
  return std::stoull(v);
}

inline std::filesystem::path hironxDescription() { return datasetsDir() / "robots/hironx/hironx.robot.json"; }
inline std::filesystem::path referenceUrdf() { return sharedDir() / "reference/hironx/HiroNX.urdf"; }

// The project's HiroNX model, loaded once for the whole test program (it is immutable).
inline std::shared_ptr<const geometry::RobotModel> hironx() {
  static const auto model = geometry::loadRobot(hironxDescription());
  return model;
}

// A folder of the test's own in the system's temporary folder (named with the process id, so
// that tests run in parallel do not share it), removed with it.
class TempDir {
 public:
  explicit TempDir(const std::string& name)
      : path_(std::filesystem::temp_directory_path() / ("cellplan_" + name + "_" + std::to_string(::getpid()))) {
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() { std::filesystem::remove_all(path_); }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

}  // namespace cellplan::test
