#include "planning/object_model.h"

#include <sstream>

#include "geometry/convex_hull.h"
#include "geometry/errors.h"
#include "geometry/input_checks.h"
#include "geometry/mesh_io.h"

namespace cellplan::planning {

using geometry::InputError;

ObjectModel makeObject(std::string name, geometry::TriangleMesh mesh, const ObjectOptions& options) {
  if (mesh.empty()) throw InputError(name + ": the mesh has no triangles");
  geometry::finiteIn(options.scale, 1e-6, 1e3, name + ": scale");
  if (options.mass) geometry::finiteIn(*options.mass, 1e-4, 100, name + ": mass (kg)");
  for (auto& v : mesh.vertices) v *= options.scale;
  ObjectModel object;
  object.name = std::move(name);
  Eigen::Vector3d lo = mesh.vertices.front(), hi = lo;
  for (const auto& v : mesh.vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  object.extent = hi - lo;
  const double size = object.extent.maxCoeff();
  std::ostringstream why;
  if (size > options.max_extent) {
    why << object.name << ": the object is " << size << " m across, more than " << options.max_extent
        << " m; if the file is in millimetres, give a scale of 0.001";
    throw InputError(why.str());
  }
  if (size < options.min_extent) {
    why << object.name << ": the object is " << size << " m across, less than " << options.min_extent
        << " m; if the file is in metres but read with a scale, check the scale";
    throw InputError(why.str());
  }
  try {
    object.hull = geometry::convexHull(mesh.vertices);
  } catch (const InputError& e) {
    throw InputError(object.name + ": degenerate mesh: " + e.what());
  }
  const geometry::MeshCheck check = geometry::checkMesh(mesh);
  geometry::MassProperties mass = geometry::massProperties(mesh, options.density);
  if (check.closed() && mass.volume < 0.0) {
    // Closed but wound inwards: the same solid, faces turned round.
    for (auto& t : mesh.triangles) std::swap(t[1], t[2]);
    mass = geometry::massProperties(mesh, options.density);
    object.warnings.push_back("the mesh's faces were wound inwards; turned round");
  }
  if (!check.closed() || mass.volume <= 0.0) {
    std::ostringstream w;
    w << "the mesh is not closed (" << check.boundary_edges << " open, " << check.non_manifold_edges
      << " non-manifold, " << check.misoriented_edges << " misoriented edges): mass properties and collision use its "
      << "convex hull";
    object.warnings.push_back(w.str());
    object.mass_from_hull = true;
    mass = geometry::massProperties(object.hull, options.density);
  }
  if (options.mass) {
    mass.inertia *= *options.mass / mass.mass;
    mass.mass = *options.mass;
  }
  object.mass = mass;
  object.mesh = std::make_shared<const geometry::TriangleMesh>(std::move(mesh));
  return object;
}

geometry::CollisionGeometry collisionGeometry(const ObjectModel& object) {
  // Not known to be convex: checked through its bounding-volume tree.
  return geometry::CollisionGeometry(
      {{geometry::Mesh{std::make_shared<geometry::TriangleMesh>(object.collisionMesh()), false},
        geometry::Pose::Identity()}});
}

geometry::CollisionGeometry hullGeometry(const ObjectModel& object) {
  return geometry::CollisionGeometry(
      {{geometry::Mesh{std::make_shared<geometry::TriangleMesh>(object.hull), true}, geometry::Pose::Identity()}});
}

ObjectModel loadObject(const std::filesystem::path& file, const ObjectOptions& options) {
  try {
    geometry::MeshFile read = geometry::readMeshFile(file);
    ObjectModel object = makeObject(file.stem().string(), std::move(read.mesh), options);
    if (read.degenerate_triangles > 0)
      object.warnings.push_back(std::to_string(read.degenerate_triangles) + " degenerate triangles dropped");
    return object;
  } catch (const InputError& e) {
    const std::string what = e.what();
    throw InputError(what.rfind(file.string(), 0) == 0 ? what : file.string() + ": " + what);
  }
}

}  // namespace cellplan::planning
