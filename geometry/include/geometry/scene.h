#pragma once
// The reconstructed cell as perception writes it and the planners read it (scene.json, DESIGN.md):
// support surfaces as polygons on planes, obstacles as meshes in files beside the scene.

#include <Eigen/Core>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "geometry/collision_world.h"
#include "geometry/pose.h"
#include "geometry/shape.h"

namespace cellplan::geometry {

struct SupportSurface {
  std::string id;
  Eigen::Vector3d normal;  // unit, up out of the surface; the plane is normal . p + offset = 0
  double offset = 0.0;
  std::vector<Eigen::Vector3d> polygon;  // on the plane, counter-clockwise seen from above
  double area_m2 = 0.0;
  double height = 0.0;  // z of the plane at the polygon's centroid

  // A frame on the surface: origin at `point` projected onto the plane, z along the normal,
  // x along the world x projected onto the plane (or y when x is the normal), turned by yaw.
  Pose frameAt(const Eigen::Vector3d& point, double yaw) const;
  // The polygon in the coordinates of frameAt(origin, 0).
  std::vector<Eigen::Vector2d> polygon2d() const;
  // Whether p, seen along the normal (its coordinates in that same frame, height dropped), falls
  // inside the polygon.
  bool covers(const Eigen::Vector3d& p) const;
};

// A support surface's polygon set up once for many covers() tests (each SupportSurface::covers
// call builds the plane's frame and the polygon in it anew).
class SurfaceCover {
 public:
  explicit SurfaceCover(const SupportSurface& surface);
  bool covers(const Eigen::Vector3d& p) const;

 private:
  Pose T_plane_world_;
  std::vector<Eigen::Vector2d> polygon_;
  Eigen::AlignedBox2d box_;
};

struct Obstacle {
  std::string id;
  // "convex" (a convex polyhedron), "support_slab", "wall_slab" (convex too), "mesh" (any closed
  // mesh), "unknown" (space no view observed: disjoint convex cells, each a connected piece of
  // the mesh, an obstacle unless the user says otherwise).
  std::string kind;
  std::filesystem::path mesh_file;
  std::shared_ptr<const TriangleMesh> mesh;
  bool convex() const { return kind != "mesh" && kind != "unknown"; }
};

// The connected pieces of a mesh (triangles that share vertices), each with its own vertices.
std::vector<TriangleMesh> connectedPieces(const TriangleMesh& mesh);

// The unknown space as one obstacle (id and kind "unknown") of disjoint axis-aligned cells. Each
// is shrunk by 0.1 mm so that no two share a vertex: mesh readers that join identical vertices
// (assimp) keep them apart, and environmentOf takes each piece as a convex cell. No link fits
// through the 0.2 mm between two cells.
Obstacle unknownObstacle(const std::vector<Eigen::AlignedBox3d>& cells);

// The cells of an unknown obstacle that are axis-aligned boxes, minus `box` (up to six boxes
// each); the other cells (turned out of axis with the scene) as they are. What an object known to
// stand there takes out of the space no view saw behind and inside it.
Obstacle withoutBox(const Obstacle& unknown, const Eigen::AlignedBox3d& box);

// A thing perception saw standing on a support surface, a candidate for the robot to move. Its
// frame is its oriented box's centre, z along its support's normal; its mesh, in that frame, is
// the convex hull of its seen points and of their footprint on the support: what no view saw of
// it is taken as solid down to the support (conservative). It stays an obstacle (its points are
// among the scene's obstacles too) for every motion but the one that moves it.
struct PerceivedObject {
  std::string id;
  std::size_t points = 0;  // seen points taken as its
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  Pose pose = Pose::Identity();                    // T_scene_object: its box's centre and axes
  Eigen::Vector3d size = Eigen::Vector3d::Zero();  // its box's edges along x, y, z of that frame
  std::string support;                             // the support surface it stands on
  std::vector<std::string> tops;                   // support surfaces that are its own top faces
  std::filesystem::path mesh_file;
  std::shared_ptr<const TriangleMesh> mesh;  // in its frame
};

struct Scene {
  std::filesystem::path source;
  std::string frame = "WAIST";
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  std::optional<Pose> camera_pose;
  std::vector<SupportSurface> support_surfaces;
  std::vector<Obstacle> obstacles;
  std::vector<PerceivedObject> objects;    // what perception found standing on the support surfaces
  std::filesystem::path environment_mesh;  // every obstacle in one file (for viewers), relative; may be empty

  const SupportSurface& surface(const std::string& id) const;  // throws InputError naming the ids there are
  const SupportSurface* largestSurface() const;                // by area (the table); nullptr when there is none
  const PerceivedObject& object(const std::string& id) const;  // throws InputError naming the ids there are
};

// Reads scene.json and the obstacle meshes beside it. Throws InputError naming the file and field
// (and the obstacle and mesh file) for: JSON over 256 MiB or nested over 64 levels; `up` or a
// normal not a unit vector within 1e-3 (normalised when it is); a coordinate, offset or height not
// finite within 100 m; a polygon of fewer than 3 distinct corners, with crossing edges, or without
// a positive area seen from above (counter-clockwise); an empty or repeated id; an obstacle kind
// other than convex, support_slab, wall_slab, mesh, unknown; a mesh path absolute or out of the
// scene's folder; a mesh readMeshFile refuses or with a vertex more than 100 m out; an object
// whose id is empty or repeated, whose support or top is no support surface of the scene, whose
// box size is not positive within 100 m, or whose mesh is refused as an obstacle's would be.
Scene readScene(const std::filesystem::path& file);

// scene.json's text for the scene (obstacle meshes named by their mesh_file, relative to the
// scene's folder); `stats_json`, a JSON object's text, is stored as "stats".
std::string sceneJson(const Scene& scene, const std::string& stats_json = "{}");

// The obstacles as the environment of a collision world.
std::vector<EnvironmentObject> environmentOf(const Scene& scene);

}  // namespace cellplan::geometry
