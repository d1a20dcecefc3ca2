#include "planning/placement_planner.h"

#include <cmath>
#include <numbers>
#include <sstream>

#include "geometry/errors.h"
#include "geometry/input_checks.h"

namespace cellplan::planning {

using geometry::Pose;

PlacementPlanner::PlacementPlanner(const ObjectModel& object, std::vector<StablePose> stable_poses,
                                   const geometry::Scene& scene, const geometry::CollisionWorld& world)
    : object_(object),
      stable_poses_(std::move(stable_poses)),
      scene_(scene),
      world_(world),
      hull_(hullGeometry(object)) {}

PlacementPlanner::Fit PlacementPlanner::tryPlacement(const geometry::SupportSurface& surface,
                                                     const geometry::Polygon2d& polygon, const StablePose& pose,
                                                     const Eigen::Vector3d& point, double yaw,
                                                     const PlacementRequest& request, Pose& T_world_object) const {
  const Pose T_world_support = surface.frameAt(point, yaw);
  // The footprint in the polygon's coordinates (the surface frame at the origin, yaw 0).
  const Pose T_plane_support = surface.frameAt(Eigen::Vector3d::Zero(), 0.0).inverse() * T_world_support;
  geometry::Polygon2d footprint;
  for (const auto& p : pose.footprint)
    footprint.push_back((T_plane_support * Eigen::Vector3d(p.x(), p.y(), 0)).head<2>());
  if (!geometry::containsConvex(polygon, footprint, request.edge_margin)) return Fit::kOffSurface;
  T_world_object = T_world_support * pose.T_support_object;
  // Checked a little above the surface (it touches that) and grown by the clearance, as a
  // lifted copy: walls and neighbours must stay that far.
  Pose T_check = T_world_object;
  T_check.translation() += (request.clearance + 1e-4) * surface.normal;
  const geometry::MovableObject probe{object_.name, hull_, std::nullopt, T_check, {}, true};
  return geometry::collidesWithEnvironment(world_, probe) ? Fit::kCollides : Fit::kFits;
}

std::vector<Placement> PlacementPlanner::onSurface(const geometry::SupportSurface& surface,
                                                   const PlacementRequest& request) const {
  const geometry::Polygon2d polygon = surface.polygon2d();
  Eigen::Vector2d lo = polygon.front(), hi = polygon.front();
  for (const auto& p : polygon) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const Pose T_world_plane = surface.frameAt(Eigen::Vector3d::Zero(), 0.0);
  std::vector<Placement> out;
  for (double u = lo.x() + 0.5 * request.spacing; u < hi.x(); u += request.spacing) {
    for (double v = lo.y() + 0.5 * request.spacing; v < hi.y(); v += request.spacing) {
      if (!geometry::contains(polygon, {u, v})) continue;
      const Eigen::Vector3d point = T_world_plane * Eigen::Vector3d(u, v, 0);
      for (const auto& pose : stable_poses_) {
        for (int k = 0; k < request.yaw_samples; ++k) {
          const double yaw = 2.0 * std::numbers::pi * k / request.yaw_samples;
          Pose T;
          if (tryPlacement(surface, polygon, pose, point, yaw, request, T) != Fit::kFits) continue;
          out.push_back({static_cast<int>(out.size()), surface.id, pose.id, yaw, T});
        }
      }
    }
  }
  return out;
}

std::vector<Placement> PlacementPlanner::everywhere(const PlacementRequest& request) const {
  std::vector<Placement> all;
  for (const auto& s : scene_.support_surfaces) {
    for (auto& p : onSurface(s, request)) {
      p.id = static_cast<int>(all.size());
      all.push_back(std::move(p));
    }
  }
  return all;
}

std::optional<Placement> PlacementPlanner::sample(std::mt19937_64& rng, const PlacementRequest& request) const {
  if (scene_.support_surfaces.empty() || stable_poses_.empty()) return std::nullopt;
  std::vector<double> areas;
  for (const auto& s : scene_.support_surfaces) areas.push_back(std::max(s.area_m2, 1e-9));
  std::discrete_distribution<std::size_t> which(areas.begin(), areas.end());
  const geometry::SupportSurface& surface = scene_.support_surfaces[which(rng)];
  const geometry::Polygon2d polygon = surface.polygon2d();
  Eigen::Vector2d lo = polygon.front(), hi = polygon.front();
  for (const auto& p : polygon) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Eigen::Vector2d uv(lo.x() + u(rng) * (hi.x() - lo.x()), lo.y() + u(rng) * (hi.y() - lo.y()));
  const StablePose& pose = stable_poses_[std::uniform_int_distribution<std::size_t>(0, stable_poses_.size() - 1)(rng)];
  const double yaw = 2.0 * std::numbers::pi * u(rng);
  if (!geometry::contains(polygon, uv)) return std::nullopt;
  const Eigen::Vector3d point = surface.frameAt(Eigen::Vector3d::Zero(), 0.0) * Eigen::Vector3d(uv.x(), uv.y(), 0);
  Pose T;
  if (tryPlacement(surface, polygon, pose, point, yaw, request, T) != Fit::kFits) return std::nullopt;
  return Placement{0, surface.id, pose.id, yaw, T};
}

bool PlacementTarget::wantsFaceOf(const StablePose& pose) const {
  return !face_down ||
         std::acos(std::clamp(pose.face_normal.dot(face_down->normalized()), -1.0, 1.0)) <= face_tolerance;
}

const std::vector<NamedFace>& namedFaces() {
  // The object standing on its base (-z) first, as an operator's list shows them.
  static const std::vector<NamedFace> faces{{"-z", -Eigen::Vector3d::UnitZ()}, {"+z", Eigen::Vector3d::UnitZ()},
                                            {"-x", -Eigen::Vector3d::UnitX()}, {"+x", Eigen::Vector3d::UnitX()},
                                            {"-y", -Eigen::Vector3d::UnitY()}, {"+y", Eigen::Vector3d::UnitY()}};
  return faces;
}

std::vector<const StablePose*> PlacementPlanner::posesWithFaceDown(const PlacementTarget& target) const {
  std::vector<const StablePose*> poses;
  for (const auto& p : stable_poses_)
    if (target.wantsFaceOf(p)) poses.push_back(&p);
  return poses;
}

std::vector<Placement> PlacementPlanner::forTarget(const PlacementTarget& target,
                                                   const PlacementRequest& request) const {
  const geometry::SupportSurface& surface = scene_.surface(target.surface);
  const geometry::Polygon2d polygon = surface.polygon2d();
  const Eigen::Vector3d point(target.point.x(), target.point.y(), 0.0);
  std::vector<double> yaws;
  if (target.yaw) {
    yaws.push_back(*target.yaw);
  } else {
    for (int k = 0; k < request.yaw_samples; ++k) yaws.push_back(2.0 * std::numbers::pi * k / request.yaw_samples);
  }
  std::vector<Placement> out;
  for (const StablePose* pose : posesWithFaceDown(target)) {
    for (double yaw : yaws) {
      Pose T;
      if (tryPlacement(surface, polygon, *pose, point, yaw, request, T) == Fit::kFits) {
        out.push_back({static_cast<int>(out.size()), surface.id, pose->id, yaw, T});
      }
    }
  }
  return out;
}

std::string PlacementPlanner::whyNot(const PlacementTarget& target, const PlacementRequest& request) const {
  const geometry::SupportSurface& surface = scene_.surface(target.surface);
  const auto poses = posesWithFaceDown(target);
  if (poses.empty()) return "the object has no stable pose with that face down";
  const geometry::Polygon2d polygon = surface.polygon2d();
  int off = 0, collides = 0;
  for (const StablePose* pose : poses) {
    for (int k = 0; k < request.yaw_samples; ++k) {
      const double yaw = target.yaw ? *target.yaw : 2.0 * std::numbers::pi * k / request.yaw_samples;
      Pose T;
      const Fit fit = tryPlacement(surface, polygon, *pose, Eigen::Vector3d(target.point.x(), target.point.y(), 0), yaw,
                                   request, T);
      off += fit == Fit::kOffSurface;
      collides += fit == Fit::kCollides;
    }
  }
  std::ostringstream why;
  if (off > 0 && collides == 0) {
    why << "the object's footprint does not fit on surface '" << surface.id << "' at (" << target.point.x() << ", "
        << target.point.y() << ")";
  } else if (collides > 0 && off == 0) {
    why << "the object would collide with the cell at (" << target.point.x() << ", " << target.point.y() << ") on '"
        << surface.id << "'";
  } else if (off + collides > 0) {
    why << "at (" << target.point.x() << ", " << target.point.y() << ") on '" << surface.id
        << "' the object either leaves the surface or collides with the cell, at every yaw and face";
  }
  return why.str();
}

PlacementTarget parsePlacementTarget(const std::string& spec) {
  PlacementTarget target;
  bool has_x = false, has_y = false;
  std::stringstream fields(spec);
  for (std::string field; std::getline(fields, field, ',');) {
    const auto eq = field.find('=');
    if (eq == std::string::npos)
      throw geometry::InputError("target '" + spec + "': field '" + field + "' is not KEY=VALUE");
    const std::string key = field.substr(0, eq), value = field.substr(eq + 1);
    // x and y within the cell's scale (metres), a yaw within two turns (degrees).
    auto number = [&](double bound) {
      try {
        std::size_t used = 0;
        const double v = std::stod(value, &used);
        if (used == value.size() && std::abs(v) <= bound) return v;
      } catch (const std::exception&) {
      }
      std::ostringstream s;
      s << "target '" << spec << "': " << key << " = '" << value << "' is not a number within +-" << bound;
      throw geometry::InputError(s.str());
    };
    if (key == "surface") {
      target.surface = value;
    } else if (key == "x") {
      target.point.x() = number(geometry::kCellScale), has_x = true;
    } else if (key == "y") {
      target.point.y() = number(geometry::kCellScale), has_y = true;
    } else if (key == "yaw") {
      target.yaw = number(720) * std::numbers::pi / 180.0;
    } else if (key == "down") {
      const auto& faces = namedFaces();
      const auto face = std::find_if(faces.begin(), faces.end(), [&](const NamedFace& f) { return value == f.name; });
      if (face == faces.end())
        throw geometry::InputError("target '" + spec + "': down = '" + value + "': use +x -x +y -y +z -z");
      target.face_down = face->down;
    } else {
      throw geometry::InputError("target '" + spec + "': unknown field '" + key + "' (surface, x, y, yaw, down)");
    }
  }
  if (target.surface.empty() || !has_x || !has_y) {
    throw geometry::InputError("target '" + spec + "': needs surface=ID,x=X,y=Y");
  }
  return target;
}

}  // namespace cellplan::planning
