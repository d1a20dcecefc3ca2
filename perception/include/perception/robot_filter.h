#pragma once
// The robot self-filter: a recording of the cell shows the robot's own arms and body; the points
// on them, or within a padding of them, are removed from each frame before reconstruction, so
// that no link becomes an obstacle or a support surface. The links are the robot model's
// collision shapes placed by forward kinematics at the frame's joint angles (joint_states.h).
#include <Eigen/Core>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "geometry/robot_model.h"
#include "perception/dataset.h"
#include "perception/point_cloud.h"

namespace cellplan::perception {

struct RobotFilterOptions {
  // The robot whose links are removed; none: no filter (its links in the data become obstacles).
  std::shared_ptr<const geometry::RobotModel> robot;
  // How far beyond a link's collision shape points go with it. The errors it covers, for a
  // HiroNX seen from 0.6-1.3 m (a camera over its table): Kinect v1 noise of 3 sigma = 3 x
  // 1.425e-3 z^2 = 7 mm at 1.3 m (quantisation included); a joint state up to 10 ms from the
  // frame at 0.5 rad/s, 3 mm at the end of the 0.6 m arm; the camera's calibration in WAIST,
  // about 5 mm at the table; gear backlash, about 1 mm at the hand: 16 mm added up, 2 cm with the
  // collision shapes' own fit. What it costs: things within 2 cm of a link go with it, which
  // only a grasped or nearly touched object is (the planner keeps its own clearance of the arms).
  double padding = 0.02;
  // The robot was not in the recording: it is assumed to stand there (a virtual one, --robot-at
  // auto). Its volume is then space no other thing fills, by that assumption, and is not made
  // unknown; the readings in it are kept, not removed: they are things where the robot is to
  // stand, obstacles the planner must see (and the note counts them).
  bool virtual_robot = false;
};

// The robot's links as the filter tests points against them: each collision shape with its
// bounding sphere, built once per robot and shared (const) by every frame and thread.
class RobotFilter {
 public:
  // Throws InputError for a padding that is not a finite number in [0, 0.2] m.
  RobotFilter(std::shared_ptr<const geometry::RobotModel> robot, double padding);

  const geometry::RobotModel& robot() const { return *robot_; }
  double padding() const { return padding_; }

  // The points of `cloud` (in WAIST) farther than the padding from every link at configuration
  // q, NaN points dropped (and the organisation with them); `removed` receives how many were
  // the robot's. Box, sphere, cylinder and capsule shapes are tested by their exact signed
  // distance; a mesh by its convex hull's face planes (the hull of a concave mesh takes its
  // hollows too, and the grown hull has sharp corners: both remove a little more, never less).
  PointCloud withoutRobot(const PointCloud& cloud, const Eigen::VectorXd& q, std::size_t* removed = nullptr) const;
  // The test withoutRobot applies to each point (in WAIST): on or within the padding of a link at q.
  std::function<bool(const Eigen::Vector3f&)> linksAt(const Eigen::VectorXd& q) const;

 private:
  struct Shapes;
  std::shared_ptr<const geometry::RobotModel> robot_;
  double padding_;
  std::shared_ptr<const Shapes> shapes_;
};

// The robot filter as perception runs it over a dataset: the robot's configuration at each frame
// and what to tell the user about it (where the joint angles came from, or why it did not run).
// It runs on posed datasets only: without the camera's pose in WAIST, where the robot stands in
// the data is unknown.
class DatasetRobotFilter {
 public:
  // Per frame: the joint-state sample nearest it (the dataset's joint_states.txt), else the
  // robot's named pose "initial" (its neutral configuration when it has none). Throws InputError
  // when the joint states do not fit the robot (jointConfigurations), before any frame is read.
  DatasetRobotFilter(const Dataset& dataset, const RobotFilterOptions& options);

  bool runs() const { return filter_.has_value(); }
  // Frame `index` of the dataset (moved into WAIST when posed) as the points to reconstruct the
  // cell from: its readings off the robot, or all its readings when the filter does not run;
  // `removed` grows by the robot's (a virtual robot's readings are kept, and counted). The frame itself is left whole
  // for what its view saw: a reading on the robot still says the ray was stopped there, and what lies behind is hidden.
  PointCloud cellPoints(PointCloud frame, std::size_t index, std::size_t& removed) const;
  // The configuration frame `index` is filtered at; only when runs().
  const Eigen::VectorXd& configuration(std::size_t index) const { return configurations_.at(index); }
  // Whether a point lies on the robot (within the padding of a link) at any frame's configuration:
  // space the robot filled while the cell was recorded, so nothing else did. Only when runs().
  std::function<bool(const Eigen::Vector3d&)> robotVolume() const;
  const std::string& note() const { return note_; }

 private:
  std::optional<RobotFilter> filter_;
  std::vector<Eigen::VectorXd> configurations_;  // one per frame
  std::string note_;
  bool virtual_robot_ = false;
};

}  // namespace cellplan::perception
