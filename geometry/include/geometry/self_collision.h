#pragma once
// The self-collision matrix: which link pairs are never checked, found by sampling (as MoveIt's
// setup assistant does): pairs joined by a joint, pairs in collision in every sample, and pairs in
// collision in none. Stored beside the robot description and checked against the URDF's fingerprint.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "geometry/robot_model.h"

namespace cellplan::geometry {

struct SelfCollisionMatrix {
  std::string urdf_fingerprint;
  int samples = 0;
  std::uint64_t seed = 0;
  std::vector<RobotDescription::AllowedCollision> allowed;
};

struct SelfCollisionSampling {
  int samples = 20000;
  std::uint64_t seed = 1;
  std::function<void(int done, int total)> progress;  // optional
};

// Samples uniformly within the joint limits; the model's own allowed pairs are ignored.
SelfCollisionMatrix computeSelfCollisionMatrix(const RobotModel& model, const SelfCollisionSampling& sampling = {});

SelfCollisionMatrix readSelfCollisionMatrix(const std::filesystem::path& file);
// Writes atomically (temporary file, then rename).
void writeSelfCollisionMatrix(const std::filesystem::path& file, const SelfCollisionMatrix& matrix);

}  // namespace cellplan::geometry
