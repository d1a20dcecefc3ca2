#include "perception/robot_filter.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <variant>

#include "geometry/convex_hull.h"
#include "geometry/errors.h"
#include "geometry/input_checks.h"
#include "geometry/kinematics.h"
#include "perception/joint_states.h"

namespace cellplan::perception {
namespace {

enum class Kind { kBox, kSphere, kCylinder, kCapsule, kHull };

// One collision shape of a link as the filter tests points against it, in the shape's frame.
// Floats, as the cloud's points are: the tests run per point of every frame.
struct FilterShape {
  geometry::LinkId link{0};
  geometry::Pose T_link_shape = geometry::Pose::Identity();
  Kind kind = Kind::kSphere;
  Eigen::Vector3f size =
      Eigen::Vector3f::Zero();          // box: half edges; sphere: x radius; cylinder, capsule: radius, half length
  std::vector<Eigen::Vector4f> planes;  // hull: unit outward normal n and d, n.p + d = 0 on the face
  Eigen::Vector3f centre = Eigen::Vector3f::Zero();  // of a sphere that bounds the shape
  float radius = 0.0f;
};

// Signed distance from the shape's surface (negative inside), exact for the primitives; for a
// hull the largest distance beyond a face plane: exact inside and over the faces, less near
// edges and corners, so a padded test there takes a little more.
float signedDistance(const FilterShape& s, const Eigen::Vector3f& p) {
  switch (s.kind) {
    case Kind::kSphere:
      return p.norm() - s.size.x();
    case Kind::kBox: {
      const Eigen::Vector3f q = p.cwiseAbs() - s.size;
      return q.cwiseMax(0.0f).norm() + std::min(q.maxCoeff(), 0.0f);
    }
    case Kind::kCylinder: {
      const Eigen::Vector2f q(p.head<2>().norm() - s.size.x(), std::abs(p.z()) - s.size.y());
      return q.cwiseMax(0.0f).norm() + std::min(q.maxCoeff(), 0.0f);
    }
    case Kind::kCapsule:
      return (p - Eigen::Vector3f(0, 0, std::clamp(p.z(), -s.size.y(), s.size.y()))).norm() - s.size.x();
    case Kind::kHull: {
      float d = -std::numeric_limits<float>::infinity();
      for (const Eigen::Vector4f& f : s.planes) d = std::max(d, f.head<3>().dot(p) + f.w());
      return d;
    }
  }
  return 0.0f;
}

// A mesh as its convex hull's face planes; a flat one (no hull) as the box of its vertices.
void meshShape(const geometry::TriangleMesh& mesh, FilterShape& s) {
  Eigen::AlignedBox3d box;
  for (const Eigen::Vector3d& v : mesh.vertices) box.extend(v);
  s.centre = box.center().cast<float>();
  s.radius = static_cast<float>(box.sizes().norm() / 2);
  try {
    const geometry::TriangleMesh hull = geometry::convexHull(mesh.vertices);
    s.kind = Kind::kHull;
    for (const Eigen::Vector3i& t : hull.triangles) {
      const Eigen::Vector3d& a = hull.vertices[t[0]];
      const Eigen::Vector3d n = (hull.vertices[t[1]] - a).cross(hull.vertices[t[2]] - a);
      if (n.norm() < 1e-15) continue;
      s.planes.emplace_back(Eigen::Vector4d(n.x(), n.y(), n.z(), 0).normalized().cast<float>());
      s.planes.back().w() = -s.planes.back().head<3>().dot(a.cast<float>());
    }
  } catch (const geometry::InputError&) {  // coplanar vertices: a plate of no thickness
    s.kind = Kind::kBox;
    s.size = (box.sizes() / 2).cast<float>();
    s.T_link_shape = s.T_link_shape * Eigen::Translation3d(box.center());
    s.centre.setZero();
  }
}

FilterShape filterShape(geometry::LinkId link, const geometry::PlacedShape& placed) {
  FilterShape s;
  s.link = link;
  s.T_link_shape = placed.pose;
  std::visit(
      [&s](const auto& g) {
        using G = std::decay_t<decltype(g)>;
        if constexpr (std::is_same_v<G, geometry::Box>) {
          s.kind = Kind::kBox, s.size = (g.size / 2).template cast<float>();
          s.radius = s.size.norm();
        } else if constexpr (std::is_same_v<G, geometry::Sphere>) {
          s.kind = Kind::kSphere, s.size.x() = static_cast<float>(g.radius), s.radius = s.size.x();
        } else if constexpr (std::is_same_v<G, geometry::Cylinder> || std::is_same_v<G, geometry::Capsule>) {
          s.kind = std::is_same_v<G, geometry::Cylinder> ? Kind::kCylinder : Kind::kCapsule;
          s.size.head<2>() = Eigen::Vector2f(static_cast<float>(g.radius), static_cast<float>(g.length / 2));
          s.radius = std::is_same_v<G, geometry::Cylinder> ? s.size.head<2>().norm() : s.size.x() + s.size.y();
        } else {
          meshShape(*g.mesh, s);
        }
      },
      placed.geometry);
  return s;
}

// A shape where the links stand at one configuration: p_shape = R p_waist + t.
struct PlacedFilterShape {
  const FilterShape* shape;
  Eigen::Matrix3f R;
  Eigen::Vector3f t;
  Eigen::Vector3f centre;  // of the bounding sphere, in WAIST
  float reach_squared;     // of the bounding sphere grown by the padding
};

std::string centimetres(double metres) {
  std::ostringstream s;
  s << metres * 100 << " cm";
  return s.str();
}

}  // namespace

struct RobotFilter::Shapes {
  std::vector<FilterShape> shapes;
};

RobotFilter::RobotFilter(std::shared_ptr<const geometry::RobotModel> robot, double padding)
    : robot_(std::move(robot)), padding_(geometry::finiteIn(padding, 0.0, 0.2, "robot filter padding (m)")) {
  auto shapes = std::make_shared<Shapes>();
  for (std::size_t l = 0; l < robot_->links().size(); ++l)
    for (const geometry::PlacedShape& s : robot_->links()[l].collision)
      shapes->shapes.push_back(filterShape(geometry::LinkId(static_cast<std::uint32_t>(l)), s));
  shapes_ = std::move(shapes);
}

std::function<bool(const Eigen::Vector3f&)> RobotFilter::linksAt(const Eigen::VectorXd& q) const {
  geometry::KinematicsData kinematics(*robot_);
  geometry::forwardKinematics(*robot_, q, kinematics);
  const float padding = static_cast<float>(padding_);
  // First the box around every grown bounding sphere (most of a cell's points are outside it),
  // then a shape's bounding sphere, then the shape.
  std::vector<PlacedFilterShape> placed;
  Eigen::AlignedBox3f robot_box;
  for (const FilterShape& s : shapes_->shapes) {
    const Eigen::Affine3f T_waist_shape = (kinematics.linkPose(s.link) * s.T_link_shape).cast<float>();
    const Eigen::Matrix3f R = T_waist_shape.linear().transpose();
    const Eigen::Vector3f centre = T_waist_shape * s.centre;
    const float reach = s.radius + padding;
    placed.push_back({&s, R, -R * T_waist_shape.translation(), centre, reach * reach});
    robot_box.extend(centre - Eigen::Vector3f::Constant(reach));
    robot_box.extend(centre + Eigen::Vector3f::Constant(reach));
  }
  return [placed = std::move(placed), robot_box, padding](const Eigen::Vector3f& p) {
    return robot_box.contains(p) && std::any_of(placed.begin(), placed.end(), [&](const PlacedFilterShape& s) {
             return (p - s.centre).squaredNorm() <= s.reach_squared &&
                    signedDistance(*s.shape, s.R * p + s.t) <= padding;
           });
  };
}

PointCloud RobotFilter::withoutRobot(const PointCloud& cloud, const Eigen::VectorXd& q, std::size_t* removed) const {
  const auto onRobot = linksAt(q);
  std::size_t on_robot = 0;
  PointCloud kept = selectPoints(cloud, [&](std::size_t i) {
    const Eigen::Vector3f& p = cloud.points[i];
    if (!p.allFinite()) return false;
    if (!onRobot(p)) return true;
    ++on_robot;
    return false;
  });
  if (removed) *removed = on_robot;
  return kept;
}

std::function<bool(const Eigen::Vector3d&)> DatasetRobotFilter::robotVolume() const {
  std::vector<Eigen::VectorXd> distinct;
  for (const Eigen::VectorXd& q : configurations_)
    if (std::none_of(distinct.begin(), distinct.end(), [&](const Eigen::VectorXd& d) { return d.isApprox(q, 1e-9); }))
      distinct.push_back(q);
  std::vector<std::function<bool(const Eigen::Vector3f&)>> tests;
  for (const Eigen::VectorXd& q : distinct) tests.push_back(filter_->linksAt(q));
  return [tests = std::move(tests)](const Eigen::Vector3d& p) {
    const Eigen::Vector3f pf = p.cast<float>();
    return std::any_of(tests.begin(), tests.end(), [&](const auto& onRobot) { return onRobot(pf); });
  };
}

DatasetRobotFilter::DatasetRobotFilter(const Dataset& dataset, const RobotFilterOptions& options) {
  if (!options.robot) {
    note_ = "no robot filter (no robot model given): the robot's links in the data are reconstructed as the cell";
    return;
  }
  const geometry::RobotModel& robot = *options.robot;
  if (!dataset.posed()) {
    note_ = "the robot filter did not run: with no camera pose in WAIST, where " + robot.name() +
            " stands in the data is unknown";
    return;
  }
  filter_.emplace(options.robot, options.padding);
  virtual_robot_ = options.virtual_robot;
  const std::string grown = ", its links grown by " + centimetres(options.padding);
  if (virtual_robot_) {
    configurations_.assign(dataset.frames.size(), robot.defaultConfiguration());
    note_ = "virtual " + robot.name() +
            " at its initial pose: the space it fills is taken as free of anything "
            "else (it is assumed to stand there), and readings there are kept as obstacles" +
            grown;
    return;
  }
  if (dataset.joint_states) {
    const std::vector<Eigen::VectorXd> samples = jointConfigurations(*dataset.joint_states, robot);
    for (const DepthFrame& f : dataset.frames) configurations_.push_back(samples.at(f.joint_state.value()));
    note_ = "robot filter: " + robot.name() + " at the joint angles of " +
            dataset.joint_states->file.filename().string() + " (the sample nearest each frame)" + grown;
    return;
  }
  const std::vector<std::string> poses = robot.namedPoseNames();
  const bool initial = std::find(poses.begin(), poses.end(), "initial") != poses.end();
  configurations_.assign(dataset.frames.size(), robot.defaultConfiguration());
  note_ = "robot filter: no joint_states.txt with the recording: " + robot.name() + " taken at " +
          (initial ? "its named pose 'initial'" : "its neutral configuration (it has no named pose 'initial')") + grown;
}

PointCloud DatasetRobotFilter::cellPoints(PointCloud frame, std::size_t index, std::size_t& removed) const {
  if (!filter_) {
    if (frame.validCount() == frame.size()) return frame;  // a cropped frame: kept as it is, not copied
    return selectPoints(frame, [&](std::size_t i) { return frame.points[i].allFinite(); });
  }
  std::size_t on_robot = 0;
  PointCloud kept = filter_->withoutRobot(frame, configurations_.at(index), &on_robot);
  removed += on_robot;
  if (virtual_robot_) return selectPoints(frame, [&](std::size_t i) { return frame.points[i].allFinite(); });
  return kept;
}

}  // namespace cellplan::perception
