#include "geometry/scene.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "geometry/errors.h"
#include "geometry/mesh_io.h"
#include "geometry/polygon2d.h"

namespace cellplan::geometry {
namespace {

using nlohmann::json;

Eigen::Vector3d vec3(const json& j) {
  const auto v = j.get<std::vector<double>>();
  if (v.size() != 3) throw InputError("expected 3 numbers, got " + std::to_string(v.size()));
  return {v[0], v[1], v[2]};
}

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

bool SupportSurface::covers(const Eigen::Vector3d& p) const {
  return contains(polygon2d(), (frameAt(Eigen::Vector3d::Zero(), 0.0).inverse() * p).head<2>());
}

const SupportSurface* Scene::largestSurface() const {
  const auto largest = std::max_element(support_surfaces.begin(), support_surfaces.end(),
                                        [](const auto& a, const auto& b) { return a.area_m2 < b.area_m2; });
  return largest == support_surfaces.end() ? nullptr : &*largest;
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
  std::ifstream in(file);
  if (!in) throw InputError(file.string() + ": cannot open scene");
  Scene scene;
  scene.source = file;
  std::string where = "";
  try {
    const json j = json::parse(in);
    if (j.value("format", "") != "cellplan.scene" || j.value("version", 0) != 1) {
      throw InputError("expected \"format\": \"cellplan.scene\", \"version\": 1");
    }
    scene.frame = j.value("frame", "WAIST");
    if (j.contains("up")) scene.up = vec3(j.at("up")).normalized();
    if (j.contains("camera_pose")) {
      where = "camera_pose: ";
      scene.camera_pose = poseFromXyzRpy(vec3(j.at("camera_pose").at("xyz")), vec3(j.at("camera_pose").at("rpy")));
    }
    scene.environment_mesh = j.value("environment_mesh", "");
    for (const auto& s : j.at("support_surfaces")) {
      SupportSurface surface;
      surface.id = s.at("id").get<std::string>();
      where = "support surface '" + surface.id + "': ";
      surface.normal = vec3(s.at("normal"));
      if (std::abs(surface.normal.norm() - 1.0) > 1e-6) throw InputError("normal is not a unit vector");
      surface.offset = s.at("offset").get<double>();
      for (const auto& p : s.at("polygon")) surface.polygon.push_back(vec3(p));
      if (surface.polygon.size() < 3) throw InputError("polygon has fewer than 3 corners");
      surface.area_m2 = s.value("area_m2", 0.0);
      surface.height = s.value("height", 0.0);
      scene.support_surfaces.push_back(std::move(surface));
    }
    for (const auto& o : j.value("obstacles", json::array())) {
      Obstacle obstacle;
      obstacle.id = o.at("id").get<std::string>();
      where = "obstacle '" + obstacle.id + "': ";
      obstacle.kind = o.value("kind", "mesh");
      obstacle.mesh_file = file.parent_path() / o.at("mesh").get<std::string>();
      obstacle.mesh = std::make_shared<const TriangleMesh>(loadMesh(obstacle.mesh_file));
      scene.obstacles.push_back(std::move(obstacle));
    }
  } catch (const json::exception& e) {
    throw InputError(file.string() + ": " + where + e.what());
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
    j["support_surfaces"].push_back({{"id", s.id}, {"normal", v3(s.normal)}, {"offset", s.offset}, {"polygon", polygon},
                                     {"area_m2", s.area_m2}, {"height", s.height}});
  }
  j["obstacles"] = json::array();
  for (const Obstacle& o : scene.obstacles)
    j["obstacles"].push_back({{"id", o.id}, {"mesh", o.mesh_file.generic_string()}, {"kind", o.kind}});
  if (!scene.environment_mesh.empty()) j["environment_mesh"] = scene.environment_mesh.generic_string();
  j["stats"] = json::parse(stats_json);
  return j.dump(1) + "\n";
}

std::vector<EnvironmentObject> environmentOf(const Scene& scene) {
  std::vector<EnvironmentObject> environment;
  for (const auto& o : scene.obstacles) {
    environment.push_back({o.id, {PlacedShape{Mesh{o.mesh, o.convex()}, Pose::Identity()}}});
  }
  return environment;
}

}  // namespace cellplan::geometry
