#pragma once
// Triangle mesh files through assimp: STL, OBJ, PLY, DAE and the other formats assimp reads.

#include <cstdint>
#include <filesystem>

#include "geometry/shape.h"

namespace cellplan::geometry {

// Past these a mesh file is refused: in any unit (millimetres included) a cell's object or
// obstacle is within a kilometre, and the largest the project reads are a few MB.
constexpr double kMaxMeshCoordinate = 1e6;
constexpr std::uintmax_t kMaxMeshFileBytes = 512u << 20;

struct MeshFile {
  TriangleMesh mesh;
  int degenerate_triangles = 0;  // dropped: two corners the same, or no area
};

// Loads every mesh of the file into one triangle mesh, vertices merged, scaled per axis, and
// checks it before any collision world sees it: every vertex finite (one NaN vertex makes FCL
// miss every contact with the mesh) and within kMaxMeshCoordinate, degenerate triangles dropped.
// Throws InputError naming the file when it is missing, too large, unreadable, has a non-finite
// or absurd vertex, or has no triangle left.
MeshFile readMeshFile(const std::filesystem::path& file, const Eigen::Vector3d& scale = Eigen::Vector3d::Ones());
// readMeshFile's mesh, with a warning on stderr naming the file when triangles were dropped.
TriangleMesh loadMesh(const std::filesystem::path& file, const Eigen::Vector3d& scale = Eigen::Vector3d::Ones());

// Writes the mesh in the format its extension names (.obj, .ply, .stl), through assimp, atomically
// (a temporary file renamed into place). Throws InputError when it cannot.
void saveMesh(const std::filesystem::path& file, const TriangleMesh& mesh);

}  // namespace cellplan::geometry
