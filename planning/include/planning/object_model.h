#pragma once
// The object to be manipulated: its mesh, convex hull and mass properties.

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "geometry/collision_world.h"
#include "geometry/mesh_properties.h"
#include "geometry/shape.h"

namespace cellplan::planning {

struct ObjectOptions {
  double scale = 1.0;          // mesh units to metres (0.001 for a file in millimetres)
  double density = 700.0;      // kg/m^3 when no mass is given (hard wood, filled plastic)
  std::optional<double> mass;  // kg; scales the inertia computed from the mesh
  double max_extent = 1.5;     // m: larger is taken for a unit mistake, not an object
  double min_extent = 0.005;   // m: smaller cannot be grasped by this hand
};

struct ObjectModel {
  std::string name;
  std::shared_ptr<const geometry::TriangleMesh> mesh;  // in the object frame, metres
  geometry::TriangleMesh hull;                         // its convex hull
  geometry::MassProperties mass;
  bool mass_from_hull = false;        // the mesh was open, so mass and collision use the hull
  Eigen::Vector3d extent;             // bounding box size
  std::vector<std::string> warnings;  // stated fallbacks, for the user to read
  // The mesh the planners collide with: the object's own when closed, else its hull.
  const geometry::TriangleMesh& collisionMesh() const { return mass_from_hull ? hull : *mesh; }
};

// Throws InputError for an empty or degenerate mesh (no volume), or one whose size says the
// unit is wrong (e.g. millimetres read as metres). An open or inconsistently wound mesh falls
// back to its convex hull, with a warning in ObjectModel::warnings.
ObjectModel makeObject(std::string name, geometry::TriangleMesh mesh, const ObjectOptions& options = {});
ObjectModel loadObject(const std::filesystem::path& file, const ObjectOptions& options = {});

// The object's shapes for collision checks, in its frame: its collision mesh (exact), and its
// convex hull (fast, conservative: for placements and as a first test).
geometry::CollisionGeometry collisionGeometry(const ObjectModel& object);
geometry::CollisionGeometry hullGeometry(const ObjectModel& object);

}  // namespace cellplan::planning
