#include "perception/model_registration.h"

#include <pcl/registration/icp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <sstream>

#include "../module/perception_module.h"
#include "geometry/errors.h"
#include "pcl_conversions.h"

namespace cellplan::perception {
namespace {

using geometry::Pose;
using Cloud = pcl::PointCloud<pcl::PointXYZ>;

// The closest point of triangle abc to p (Ericson, Real-Time Collision Detection, 5.1.5).
Eigen::Vector3d closestOnTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                  const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + d1 / (d1 - d3) * ab;
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + d2 / (d2 - d6) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0) return b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b);
  const double denominator = 1.0 / (va + vb + vc);
  return a + ab * (vb * denominator) + ac * (vc * denominator);
}

double distanceToSurface(const geometry::TriangleMesh& mesh, const Eigen::Vector3d& p) {
  double best = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3d q = closestOnTriangle(p, mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]]);
    best = std::min(best, (q - p).squaredNorm());
  }
  return std::sqrt(best);
}

// Points spread over the mesh's surface by area, from a fixed seed (the same fit every run), and
// their faces' outward normals.
Cloud::Ptr surfaceSamples(const geometry::TriangleMesh& mesh, std::size_t count,
                          std::vector<Eigen::Vector3d>* normals = nullptr) {
  std::vector<double> area;
  for (const Eigen::Vector3i& t : mesh.triangles)
    area.push_back(0.5 *
                   (mesh.vertices[t[1]] - mesh.vertices[t[0]]).cross(mesh.vertices[t[2]] - mesh.vertices[t[0]]).norm());
  double total = 0;
  for (double a : area) total += a;
  if (!(total > 0)) throw geometry::InputError("the model's mesh has no area");
  std::mt19937_64 rng(1);
  std::discrete_distribution<std::size_t> pick(area.begin(), area.end());
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto out = std::make_shared<Cloud>();
  for (std::size_t k = 0; k < count; ++k) {
    const Eigen::Vector3i& t = mesh.triangles[pick(rng)];
    double u = unit(rng), v = unit(rng);
    if (u + v > 1) u = 1 - u, v = 1 - v;
    const Eigen::Vector3d p = mesh.vertices[t[0]] + u * (mesh.vertices[t[1]] - mesh.vertices[t[0]]) +
                              v * (mesh.vertices[t[2]] - mesh.vertices[t[0]]);
    out->push_back(pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())));
    if (normals)
      normals->push_back(
          (mesh.vertices[t[1]] - mesh.vertices[t[0]]).cross(mesh.vertices[t[2]] - mesh.vertices[t[0]]).normalized());
  }
  return out;
}

// The object's seen points: the cloud's within `margin` of its mesh (a convex hull, in its frame).
std::vector<Eigen::Vector3d> seenPoints(const PointCloud& cloud, const geometry::PerceivedObject& object,
                                        double margin) {
  std::vector<Eigen::Vector4d> planes;
  const geometry::TriangleMesh& m = *object.mesh;
  for (const Eigen::Vector3i& t : m.triangles) {
    const Eigen::Vector3d n = (m.vertices[t[1]] - m.vertices[t[0]]).cross(m.vertices[t[2]] - m.vertices[t[0]]);
    if (n.norm() < 1e-12) continue;
    planes.emplace_back(n.x() / n.norm(), n.y() / n.norm(), n.z() / n.norm(), -n.normalized().dot(m.vertices[t[0]]));
  }
  const Pose T_object_scene = object.pose.inverse();
  std::vector<Eigen::Vector3d> out;
  for (const Eigen::Vector3f& pf : cloud.points) {
    if (!pf.allFinite()) continue;
    const Eigen::Vector3d p = pf.cast<double>(), q = T_object_scene * p;
    if (std::all_of(planes.begin(), planes.end(),
                    [&](const Eigen::Vector4d& h) { return h.head<3>().dot(q) + h.w() <= margin; }))
      out.push_back(p);
  }
  return out;
}

// Initial alignments: the model's box centre on the object's, each of its six axis directions
// along the object's up, at four headings about it. Those whose height is far from the object's
// (beyond half of it and 2 cm) are left out: the object was seen standing that high.
std::vector<Pose> initialGuesses(const geometry::TriangleMesh& model, const geometry::PerceivedObject& object) {
  Eigen::AlignedBox3d box;
  for (const Eigen::Vector3d& v : model.vertices) box.extend(v);
  const Eigen::Vector3d centre = box.center(), size = box.sizes();
  std::vector<Pose> out;
  for (int axis = 0; axis < 3; ++axis) {
    if (std::abs(size[axis] - object.size.z()) > 0.5 * object.size.z() + 0.02) continue;
    for (double sign : {1.0, -1.0}) {
      // R_object_model: the model's `axis` (signed) up along the object's z.
      const Eigen::Vector3d up = sign * Eigen::Vector3d::Unit(axis);
      const Eigen::Matrix3d tilt = Eigen::Quaterniond::FromTwoVectors(up, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      for (int k = 0; k < 4; ++k) {
        const Eigen::Matrix3d R = Eigen::AngleAxisd(k * M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix() * tilt;
        Pose T_object_model = Pose::Identity();
        T_object_model.linear() = R;
        // The model's box centre at the object's box centre, its bottom on the object's bottom.
        const double bottom = (R * (box.min() - centre)).cwiseMin(R * (box.max() - centre)).z();
        T_object_model.translation() = -R * centre + Eigen::Vector3d(0, 0, -0.5 * object.size.z() - bottom);
        out.push_back(object.pose * T_object_model);
      }
    }
  }
  return out;
}

}  // namespace

ModelFit registerModelInModule(const geometry::TriangleMesh& model, const PointCloud& cloud,
                               const geometry::PerceivedObject& object, const OccupancyMap* free_space,
                               const RegistrationOptions& o) {
  const std::vector<Eigen::Vector3d> seen = seenPoints(cloud, object, o.object_margin);
  if (seen.size() < 20)
    throw geometry::InputError(object.id + ": only " + std::to_string(seen.size()) + " seen points to fit a model to");
  std::vector<Eigen::Vector3d> normals;
  const Cloud::Ptr target = surfaceSamples(model, o.surface_samples, &normals);
  ModelFit best;
  best.rms = std::numeric_limits<double>::infinity();
  best.points = seen.size();
  for (const Pose& guess : initialGuesses(model, object)) {
    // Seen points into the model's frame as guessed, fitted there to its surface.
    auto source = std::make_shared<Cloud>();
    const Pose T_model_scene = guess.inverse();
    for (const Eigen::Vector3d& p : seen) {
      const Eigen::Vector3f q = (T_model_scene * p).cast<float>();
      source->push_back(pcl::PointXYZ(q.x(), q.y(), q.z()));
    }
    pcl::IterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> icp;
    icp.setInputSource(source);
    icp.setInputTarget(target);
    icp.setMaxCorrespondenceDistance(0.03);
    icp.setMaximumIterations(60);
    icp.setTransformationEpsilon(1e-9);
    Cloud aligned;
    icp.align(aligned);
    const Eigen::Matrix4d A = icp.getFinalTransformation().cast<double>();
    Pose refined = Pose::Identity();
    refined.matrix() = A;
    const Pose T_scene_model = guess * refined.inverse();
    // Measured on every seen point, to the model's surface itself.
    const Pose to_model = T_scene_model.inverse();
    double sum = 0;
    std::size_t inliers = 0;
    for (const Eigen::Vector3d& p : seen) {
      const double d = distanceToSurface(model, to_model * p);
      sum += d * d;
      inliers += d <= o.inlier_distance;
    }
    const double rms = std::sqrt(sum / static_cast<double>(seen.size()));
    // Standing on the object's support (its box's bottom, z along the support's normal): a fit
    // that sinks the model into the table or floats it is no fit of a thing that stands there.
    double lowest = std::numeric_limits<double>::infinity();
    const Pose T_object_model = object.pose.inverse() * T_scene_model;
    for (const Eigen::Vector3d& v : model.vertices) lowest = std::min(lowest, (T_object_model * v).z());
    const double standing = lowest + 0.5 * object.size.z();
    if (std::abs(standing) > o.max_standing_gap) {
      if (!std::isfinite(best.rms)) best.standing = standing;
      continue;
    }
    if (rms < best.rms) {
      best.standing = standing;
      best.rms = rms, best.T_scene_model = T_scene_model;
      best.inlier_share = static_cast<double>(inliers) / static_cast<double>(seen.size());
    }
  }
  if (!std::isfinite(best.rms)) {
    std::ostringstream why;
    why.precision(1);
    why << std::fixed << "the model fits " << object.id << " in no way standing on its support (within "
        << o.max_standing_gap * 1e3 << " mm)";
    if (std::isfinite(best.standing)) why << ": the best fits leave it " << best.standing * 1e3 << " mm off";
    best.why = why.str();
    return best;
  }
  if (free_space) {
    // Each surface point is tested a voxel's edge inside the model (a quarter of its thinnest side
    // at most), and counts when its voxel and the six beside it were all seen empty: the voxels
    // the true surface cuts, whichever way the grid runs across it, are partly free; space a
    // voxel clear of every seen surface is free whole.
    Eigen::AlignedBox3d box;
    for (const Eigen::Vector3d& v : model.vertices) box.extend(v);
    const double edge = free_space->resolution(), inset = std::min(edge, 0.25 * box.sizes().minCoeff());
    const auto clearlyFree = [&](const Eigen::Vector3d& p) {
      if (free_space->at(p) != Space::Free) return false;
      for (int axis = 0; axis < 3; ++axis)
        for (double side : {-edge, edge})
          if (free_space->at(p + side * Eigen::Vector3d::Unit(axis)) != Space::Free) return false;
      return true;
    };
    std::size_t in_free = 0;
    for (std::size_t k = 0; k < target->size(); ++k) {
      const Eigen::Vector3d q = (*target)[k].getVector3fMap().cast<double>() - inset * normals[k];
      in_free += clearlyFree(best.T_scene_model * q);
    }
    best.in_free = static_cast<double>(in_free) / static_cast<double>(target->size());
  }
  best.accepted = best.rms <= o.max_rms && best.inlier_share >= o.min_inlier_share && best.in_free <= o.max_in_free;
  std::ostringstream why;
  why.precision(1);
  why << std::fixed << "the model fits " << best.points << " seen points of " << object.id << " with RMS "
      << best.rms * 1e3 << " mm, " << best.inlier_share * 100 << " % within " << o.inlier_distance * 1e3 << " mm";
  if (free_space) why << ", " << best.in_free * 100 << " % of its surface in space seen empty";
  if (!best.accepted)
    why << ": a poor fit (at most " << o.max_rms * 1e3 << " mm RMS, at least " << o.min_inlier_share * 100
        << " % within, at most " << o.max_in_free * 100 << " % in space seen empty)";
  best.why = why.str();
  return best;
}

}  // namespace cellplan::perception
