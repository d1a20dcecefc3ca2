#pragma once
// Paths and shared fixtures of the tests.

#include <gtest/gtest.h>

#include <filesystem>
#include <memory>

#include "geometry/robot_loader.h"

namespace cellplan::test {

inline std::filesystem::path datasetsDir() { return CELLPLAN_DATASETS_DIR; }
inline std::filesystem::path hironxDescription() { return datasetsDir() / "robots/hironx/hironx.robot.json"; }
inline std::filesystem::path sharedDir() { return CELLPLAN_SHARED_DIR; }
inline std::filesystem::path referenceUrdf() { return sharedDir() / "reference/hironx/HiroNX.urdf"; }

// The project's HiroNX model, loaded once for the whole test program (it is immutable).
inline std::shared_ptr<const geometry::RobotModel> hironx() {
  static const auto model = geometry::loadRobot(hironxDescription());
  return model;
}

}  // namespace cellplan::test
