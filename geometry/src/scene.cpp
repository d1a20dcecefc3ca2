#include "geometry/scene.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <numeric>
#include <set>
#include <sstream>

#include "geometry/errors.h"
#include "geometry/file_io.h"
#include "geometry/input_checks.h"
#include "geometry/mesh_io.h"
#include "geometry/polygon2d.h"

namespace cellplan::geometry {
namespace {

using nlohmann::json;

// Three finite numbers within the cell's scale (a coordinate, or with `scale` an angle's bound).
Eigen::Vector3d vec3(const json& j, double scale = kCellScale) {
  const auto v = j.get<std::vector<double>>();
  if (v.size() != 3) throw InputError("expected 3 numbers, got " + std::to_string(v.size()));
  for (double x : v) finiteIn(x, -scale, scale, "a coordinate");
  return {v[0], v[1], v[2]};
}

// A direction: finite, of length 1 within 1e-3 (what a writer's rounding leaves), normalised.
Eigen::Vector3d unitVector(const json& j, const std::string& what) {
  const Eigen::Vector3d v = vec3(j);
  if (std::abs(v.norm() - 1.0) > 1e-3) {
    std::ostringstream s;
    s << what << " [" << v.transpose() << "] is not a unit vector (length " << v.norm() << ")";
    throw InputError(s.str());
  }
  return v.normalized();
}

double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

// Whether segments ab and cd cross at a point inside both (touching ends do not count).
bool properlyCross(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                   const Eigen::Vector2d& d) {
  const double d1 = cross(b - a, c - a), d2 = cross(b - a, d - a), d3 = cross(d - c, a - c), d4 = cross(d - c, b - c);
  return ((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0));
}

// A support polygon the planners can use: 3 or more distinct corners, a positive area seen from
// above (counter-clockwise), no two edges crossing.
void checkPolygon(const SupportSurface& surface) {
  const Polygon2d p = surface.polygon2d();
  std::size_t distinct = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    if ((p[i] - p[(i + 1) % p.size()]).norm() > 1e-9) ++distinct;
  if (distinct < 3) throw InputError("polygon has fewer than 3 distinct corners");
  const std::size_t n = p.size();
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 2; j < n; ++j)
      if (!(i == 0 && j == n - 1) && properlyCross(p[i], p[(i + 1) % n], p[j], p[(j + 1) % n]))
        throw InputError("polygon edges " + std::to_string(i) + " and " + std::to_string(j) + " cross");
  if (!(signedArea(p) > 1e-8)) throw InputError("polygon has no area seen from above (or runs clockwise)");
}

// An obstacle's mesh file: relative to the scene, inside its folder.
std::filesystem::path meshPathOf(const std::filesystem::path& scene_file, const std::string& name) {
  const std::filesystem::path relative(name);
  if (relative.empty() || relative.is_absolute())
    throw InputError("mesh '" + name + "' must be a path relative to the scene");
  for (const auto& part : relative.lexically_normal())
    if (part == "..") throw InputError("mesh '" + name + "' is outside the scene's folder");
  return scene_file.parent_path() / relative;
}

// A mesh of the cell (an obstacle's, an object's): read, and within the cell's scale.
std::shared_ptr<const TriangleMesh> cellMesh(const std::filesystem::path& file) {
  TriangleMesh mesh = loadMesh(file);
  for (const Eigen::Vector3d& v : mesh.vertices) {
    if (v.cwiseAbs().maxCoeff() > kCellScale)
      throw InputError(file.string() + ": a vertex is more than 100 m out (a mesh in millimetres?)");
  }
  return std::make_shared<const TriangleMesh>(std::move(mesh));
}

const std::set<std::string> kObstacleKinds{"convex", "support_slab", "wall_slab", "mesh", "unknown"};

}  // namespace

Pose SupportSurface::frameAt(const Eigen::Vector3d& point, double yaw) const {
  const Eigen::Vector3d z = normal.normalized();
  Eigen::Vector3d x = Eigen::Vector3d::UnitX() - z.x() * z;
  if (x.norm() < 1e-6) x = Eigen::Vector3d::UnitY() - z.y() * z;
  x.normalize();
  Pose T = Pose::Identity();
  T.linear() << x, z.cross(x), z;
  T.linear() = T.linear() * Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = point - (z.dot(point) + offset) * z;  // projected onto the plane
  return T;
}

std::vector<Eigen::Vector2d> SupportSurface::polygon2d() const {
  const Pose T = frameAt(Eigen::Vector3d::Zero(), 0.0);
  std::vector<Eigen::Vector2d> out;
  for (const auto& p : polygon) out.push_back((T.inverse() * p).head<2>());
  return out;
}

bool SupportSurface::covers(const Eigen::Vector3d& p) const { return SurfaceCover(*this).covers(p); }

SurfaceCover::SurfaceCover(const SupportSurface& surface)
    : T_plane_world_(surface.frameAt(Eigen::Vector3d::Zero(), 0.0).inverse()), polygon_(surface.polygon2d()) {
  for (const Eigen::Vector2d& q : polygon_) box_.extend(q);
}

bool SurfaceCover::covers(const Eigen::Vector3d& p) const {
  const Eigen::Vector2d q = (T_plane_world_ * p).head<2>();
  return box_.contains(q) && contains(polygon_, q);
}

const SupportSurface* Scene::largestSurface() const {
  const auto largest = std::max_element(support_surfaces.begin(), support_surfaces.end(),
                                        [](const auto& a, const auto& b) { return a.area_m2 < b.area_m2; });
  return largest == support_surfaces.end() ? nullptr : &*largest;
}

const PerceivedObject& Scene::object(const std::string& id) const {
  for (const auto& o : objects)
    if (o.id == id) return o;
  std::string ids;
  for (const auto& o : objects) ids += (ids.empty() ? "" : ", ") + o.id;
  throw InputError(source.string() + ": no perceived object '" + id + "' (" +
                   (ids.empty() ? std::string("none was perceived") : "there are: " + ids) + ")");
}

const SupportSurface& Scene::surface(const std::string& id) const {
  for (const auto& s : support_surfaces) {
    if (s.id == id) return s;
  }
  std::string ids;
  for (const auto& s : support_surfaces) ids += (ids.empty() ? "" : ", ") + s.id;
  throw InputError(source.string() + ": no support surface '" + id + "' (there are: " + ids + ")");
}

Scene readScene(const std::filesystem::path& file) {
  const std::string text = readJsonText(file);
  Scene scene;
  scene.source = file;
  std::string where = "";
  try {
    const json j = json::parse(text);
    if (!j.is_object() || j.value("format", "") != "cellplan.scene" || j.value("version", 0) != 1) {
      throw InputError("expected \"format\": \"cellplan.scene\", \"version\": 1");
    }
    scene.frame = j.value("frame", "WAIST");
    if (j.contains("up")) scene.up = unitVector(j.at("up"), "up");
    if (j.contains("camera_pose")) {
      where = "camera_pose: ";
      scene.camera_pose =
          poseFromXyzRpy(vec3(j.at("camera_pose").at("xyz")), vec3(j.at("camera_pose").at("rpy"), 100.0));
    }
    where = "environment_mesh: ";
    scene.environment_mesh = j.value("environment_mesh", "");
    // An item's id, unique among its kind's; `where` names the item from then on.
    std::set<std::string> ids;
    const auto uniqueId = [&](const json& item, const std::string& kind) {
      std::string id = item.at("id").get<std::string>();
      where = kind + " '" + id + "': ";
      if (id.empty() || !ids.insert(id).second) throw InputError("the id is empty or not unique");
      return id;
    };
    for (const auto& s : j.at("support_surfaces")) {
      SupportSurface surface;
      surface.id = uniqueId(s, "support surface");
      surface.normal = unitVector(s.at("normal"), "normal");
      surface.offset = finiteIn(s.at("offset").get<double>(), -kCellScale, kCellScale, "offset");
      for (const auto& p : s.at("polygon")) surface.polygon.push_back(vec3(p));
      if (surface.polygon.size() < 3) throw InputError("polygon has fewer than 3 corners");
      checkPolygon(surface);
      surface.area_m2 = finiteIn(s.value("area_m2", 0.0), 0, kCellScale * kCellScale, "area_m2");
      surface.height = finiteIn(s.value("height", 0.0), -kCellScale, kCellScale, "height");
      scene.support_surfaces.push_back(std::move(surface));
    }
    ids.clear();
    for (const auto& o : j.value("obstacles", json::array())) {
      Obstacle obstacle;
      obstacle.id = uniqueId(o, "obstacle");
      obstacle.kind = o.value("kind", "mesh");
      if (!kObstacleKinds.count(obstacle.kind))
        throw InputError("kind '" + obstacle.kind + "' is not one of convex, support_slab, wall_slab, mesh, unknown");
      obstacle.mesh_file = meshPathOf(file, o.at("mesh").get<std::string>());
      obstacle.mesh = cellMesh(obstacle.mesh_file);
      scene.obstacles.push_back(std::move(obstacle));
    }
    ids.clear();
    for (const auto& o : j.value("objects", json::array())) {
      PerceivedObject object;
      object.id = uniqueId(o, "object");
      if (!o.at("points").is_number_unsigned()) throw InputError("points must be a whole number >= 0");
      object.points = o.at("points").get<std::size_t>();
      object.centroid = vec3(o.at("centroid"));
      const json& box = o.at("box");
      object.pose = poseFromXyzRpy(vec3(box.at("xyz")), vec3(box.at("rpy"), 100.0));
      object.size = vec3(box.at("size"));
      if (!(object.size.minCoeff() > 0)) throw InputError("box size must be positive");
      const auto surfaceNamed = [&](const std::string& id, const char* what) {
        for (const SupportSurface& s : scene.support_surfaces)
          if (s.id == id) return id;
        throw InputError(std::string(what) + " '" + id + "' is no support surface of the scene");
      };
      object.support = surfaceNamed(o.at("support").get<std::string>(), "support");
      for (const auto& t : o.value("tops", json::array()))
        object.tops.push_back(surfaceNamed(t.get<std::string>(), "top"));
      object.mesh_file = meshPathOf(file, o.at("mesh").get<std::string>());
      object.mesh = cellMesh(object.mesh_file);
      scene.objects.push_back(std::move(object));
    }
  } catch (const json::exception& e) {
    throw InputError(file.string() + ": " + where + printable(e.what()));
  } catch (const InputError& e) {
    throw InputError(file.string() + ": " + where + e.what());
  }
  return scene;
}

std::string sceneJson(const Scene& scene, const std::string& stats_json) {
  const auto v3 = [](const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); };
  json j = {{"format", "cellplan.scene"}, {"version", 1}, {"frame", scene.frame}, {"up", v3(scene.up)}};
  if (scene.camera_pose) {
    j["camera_pose"] = {{"xyz", v3(scene.camera_pose->translation())},
                        {"rpy", v3(rpyFromRotation(scene.camera_pose->linear()))}};
  }
  j["support_surfaces"] = json::array();
  for (const SupportSurface& s : scene.support_surfaces) {
    json polygon = json::array();
    for (const Eigen::Vector3d& p : s.polygon) polygon.push_back(v3(p));
    j["support_surfaces"].push_back({{"id", s.id},
                                     {"normal", v3(s.normal)},
                                     {"offset", s.offset},
                                     {"polygon", polygon},
                                     {"area_m2", s.area_m2},
                                     {"height", s.height}});
  }
  j["obstacles"] = json::array();
  for (const Obstacle& o : scene.obstacles)
    j["obstacles"].push_back({{"id", o.id}, {"mesh", o.mesh_file.generic_string()}, {"kind", o.kind}});
  j["objects"] = json::array();
  for (const PerceivedObject& o : scene.objects) {
    j["objects"].push_back(
        {{"id", o.id},
         {"points", o.points},
         {"centroid", v3(o.centroid)},
         {"box",
          {{"xyz", v3(o.pose.translation())}, {"rpy", v3(rpyFromRotation(o.pose.linear()))}, {"size", v3(o.size)}}},
         {"support", o.support},
         {"tops", o.tops},
         {"mesh", o.mesh_file.generic_string()}});
  }
  if (!scene.environment_mesh.empty()) j["environment_mesh"] = scene.environment_mesh.generic_string();
  j["stats"] = json::parse(stats_json);
  return j.dump(1) + "\n";
}

std::vector<TriangleMesh> connectedPieces(const TriangleMesh& mesh) {
  // Union-find over the vertices, joined along each triangle's edges.
  std::vector<int> parent(mesh.vertices.size());
  std::iota(parent.begin(), parent.end(), 0);
  const auto root = [&](int v) {
    while (parent[v] != v) v = parent[v] = parent[parent[v]];
    return v;
  };
  for (const Eigen::Vector3i& t : mesh.triangles) {
    parent[root(t[1])] = root(t[0]);
    parent[root(t[2])] = root(t[0]);
  }
  std::map<int, std::size_t> piece_of_root;
  std::vector<TriangleMesh> pieces;
  std::vector<int> new_index(mesh.vertices.size(), -1);
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const auto [it, added] = piece_of_root.emplace(root(t[0]), pieces.size());
    if (added) pieces.emplace_back();
    TriangleMesh& piece = pieces[it->second];
    Eigen::Vector3i f;
    for (int k = 0; k < 3; ++k) {
      if (new_index[t[k]] < 0) {
        new_index[t[k]] = static_cast<int>(piece.vertices.size());
        piece.vertices.push_back(mesh.vertices[t[k]]);
      }
      f[k] = new_index[t[k]];
    }
    piece.triangles.push_back(f);
  }
  return pieces;
}

Obstacle unknownObstacle(const std::vector<Eigen::AlignedBox3d>& cells) {
  TriangleMesh mesh;
  for (const Eigen::AlignedBox3d& cell : cells)
    if ((cell.sizes().array() > 1e-3).all())
      appendBox(mesh, Eigen::AlignedBox3d(cell.min().array() + 1e-4, cell.max().array() - 1e-4));
  Obstacle o;
  o.id = "unknown";
  o.kind = "unknown";
  o.mesh = std::make_shared<const TriangleMesh>(std::move(mesh));
  return o;
}

namespace {

// a minus b as up to six disjoint boxes: the slabs below and above b in z, then the ones beside
// it in y within b's z range, then in x within both. Slabs under a millimetre thick are dropped:
// no link fits through them, and unknownObstacle's shrinking would turn them inside out.
std::vector<Eigen::AlignedBox3d> subtract(Eigen::AlignedBox3d a, const Eigen::AlignedBox3d& b) {
  if (!a.intersects(b)) return {a};
  std::vector<Eigen::AlignedBox3d> out;
  constexpr double kThinnest = 1e-3;
  for (int axis = 2; axis >= 0; --axis) {
    if (a.min()[axis] < b.min()[axis] - kThinnest) {
      Eigen::AlignedBox3d below = a;
      below.max()[axis] = b.min()[axis];
      out.push_back(below);
      a.min()[axis] = b.min()[axis];
    }
    if (a.max()[axis] > b.max()[axis] + kThinnest) {
      Eigen::AlignedBox3d above = a;
      above.min()[axis] = b.max()[axis];
      out.push_back(above);
      a.max()[axis] = b.max()[axis];
    }
  }
  return out;  // what is left of a lies inside b
}

}  // namespace

Obstacle withoutBox(const Obstacle& unknown, const Eigen::AlignedBox3d& box) {
  std::vector<Eigen::AlignedBox3d> cells;
  TriangleMesh turned;  // cells that are not axis-aligned boxes, kept whole
  for (TriangleMesh& piece : connectedPieces(*unknown.mesh)) {
    Eigen::AlignedBox3d bounds;
    for (const Eigen::Vector3d& v : piece.vertices) bounds.extend(v);
    const bool aligned =
        piece.vertices.size() == 8 &&
        std::all_of(piece.vertices.begin(), piece.vertices.end(), [&](const Eigen::Vector3d& v) {
          return ((v - bounds.min()).cwiseAbs().array() < 1e-9 || (v - bounds.max()).cwiseAbs().array() < 1e-9).all();
        });
    if (!aligned) {
      appendMesh(turned, piece);
      continue;
    }
    // Grown back to the whole cell unknownObstacle shrank, so that the pieces shrink once more.
    for (const Eigen::AlignedBox3d& rest :
         subtract(Eigen::AlignedBox3d(bounds.min().array() - 1e-4, bounds.max().array() + 1e-4), box))
      cells.push_back(rest);
  }
  Obstacle out = unknownObstacle(cells);
  out.id = unknown.id;
  TriangleMesh mesh = *out.mesh;
  appendMesh(mesh, turned);
  out.mesh = std::make_shared<const TriangleMesh>(std::move(mesh));
  out.mesh_file = unknown.mesh_file;
  return out;
}

std::vector<EnvironmentObject> environmentOf(const Scene& scene) {
  std::vector<EnvironmentObject> environment;
  for (const auto& o : scene.obstacles) {
    EnvironmentObject object{o.id, {}};
    if (o.kind == "unknown") {
      // One convex shape per cell: a collision model of the union, inside and out, where one
      // mesh of it would only collide with its faces.
      for (TriangleMesh& piece : connectedPieces(*o.mesh))
        object.shapes.push_back(
            PlacedShape{Mesh{std::make_shared<const TriangleMesh>(std::move(piece)), true}, Pose::Identity()});
    } else {
      object.shapes.push_back(PlacedShape{Mesh{o.mesh, o.convex()}, Pose::Identity()});
    }
    environment.push_back(std::move(object));
  }
  return environment;
}

}  // namespace cellplan::geometry
