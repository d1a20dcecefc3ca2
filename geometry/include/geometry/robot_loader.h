#pragma once
// Reading robots from files. A robot description file (JSON, format "cellplan.robot") names a URDF
// and adds what URDF cannot say: joint groups, arms with their tool frames, named poses, and the
// self-collision matrix file. A bare URDF loads too, with no groups, arms or poses.

#include <filesystem>
#include <memory>

#include "geometry/robot_model.h"

namespace cellplan::geometry {

// URDF through urdfdom. Collision meshes are read with assimp, relative to the URDF's folder
// ("package://name/" is resolved to the folder above the URDF's). Throws InputError naming the
// file and element: malformed XML (with line), a joint with no limits, an unknown joint type,
// a missing or unreadable mesh.
RobotDescription readUrdf(const std::filesystem::path& urdf_file);

enum class SelfCollisionMatrixUse { kLoad, kSkip };  // kSkip: to compute a new matrix

// A robot description file, or a URDF (by extension .urdf).
RobotDescription readRobotDescription(const std::filesystem::path& file,
                                      SelfCollisionMatrixUse matrix = SelfCollisionMatrixUse::kLoad);

// The self-collision matrix file a robot description names; throws InputError if it names none.
std::filesystem::path selfCollisionMatrixPath(const std::filesystem::path& description_file);

std::shared_ptr<const RobotModel> loadRobot(const std::filesystem::path& file);

// Hash of a file's bytes, as hex, to tell when a stored self-collision matrix is stale.
std::string fileFingerprint(const std::filesystem::path& file);

}  // namespace cellplan::geometry
