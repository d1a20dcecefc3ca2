// The plan as a bag (execution/bag_export.h), read back with rosbag (no master) and compared with
// the plan: the points the controller is sent, on one time line; a DisplayTrajectory carrying
// the robot's URDF name, one trajectory per step ending where the step ends; the object's path
// as markers. A plan that fails the motion check writes nothing.

#include <gtest/gtest.h>
#include <moveit_msgs/DisplayTrajectory.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <trajectory_msgs/JointTrajectory.h>
#include <visualization_msgs/MarkerArray.h>

#include <algorithm>

#include "execution/bag_export.h"
#include "execution/controller.h"
#include "geometry/errors.h"
#include "test_plans.h"
#include "test_support.h"

namespace cellplan::test {
namespace {

namespace fs = std::filesystem;
using execution::MotionChecker;

template <typename Message>
std::vector<Message> read(const fs::path& file, const std::string& topic) {
  rosbag::Bag bag(file.string(), rosbag::bagmode::Read);
  std::vector<Message> messages;
  for (const rosbag::MessageInstance& m : rosbag::View(bag, rosbag::TopicQuery(topic))) {
    EXPECT_EQ(m.getDataType(), ros::message_traits::DataType<Message>::value()) << topic;
    EXPECT_EQ(m.getMD5Sum(), ros::message_traits::MD5Sum<Message>::value()) << topic;
    if (const auto message = m.instantiate<Message>()) messages.push_back(*message);
  }
  return messages;
}

Eigen::VectorXd vector(const std::vector<double>& v) {
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

class BagExport : public ::testing::Test {
 protected:
  void SetUp() override {
    folder_ = fs::temp_directory_path() / ("cellplan_bag_export_" + std::to_string(::getpid()));
    fs::create_directories(folder_);
  }
  void TearDown() override { fs::remove_all(folder_); }
  fs::path folder_;
};

TEST_F(BagExport, ReadBackItIsThePlanAsTheControllerIsSentIt) {
  const auto& robot = *hironx();
  const planning::Plan plan = rightPickAndPlace(robot);
  const execution::TimingLimits limits = execution::timingLimits(robot);
  const std::vector<Eigen::Vector3d> object_path{
      {0.30, -0.25, -0.15}, {0.30, -0.25, -0.07}, {0.30, -0.10, -0.07}, {0.30, -0.10, -0.15}};
  const fs::path file = folder_ / "plan.bag";
  const double total = execution::writePlanBag(file, MotionChecker(hironx(), nullptr), plan, limits, object_path, 0.05);

  // The whole plan on one time line: each step's sent points, its first one (the previous
  // step's last) once.
  const auto trajectories = read<trajectory_msgs::JointTrajectory>(file, execution::kBagTrajectoryTopic);
  ASSERT_EQ(trajectories.size(), 1u);
  const auto& whole = trajectories.front();
  ASSERT_EQ(whole.joint_names.size(), static_cast<std::size_t>(robot.variableCount()));
  for (int v = 0; v < robot.variableCount(); ++v) EXPECT_EQ(whole.joint_names[v], robot.variableName(v));
  // executedPoints gives each point with the duration of the segment that ends at it.
  std::vector<std::pair<double, Eigen::VectorXd>> expected;
  double start = 0.0;
  for (const auto& step : plan.steps) {
    const execution::TimedPath timed = execution::parameterize(step.path, limits);
    double t = start;
    for (const auto& [segment, q] : execution::executedPoints(timed, 0.05)) {
      t += segment;
      if (segment > 0.0 || expected.empty()) expected.emplace_back(t, q);
    }
    start += timed.duration();
    EXPECT_NEAR(t, start, 1e-9);
  }
  ASSERT_EQ(whole.points.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    // Durations travel as integer nanoseconds.
    EXPECT_NEAR(whole.points[i].time_from_start.toSec(), expected[i].first, 1e-9) << "point " << i;
    EXPECT_LT((vector(whole.points[i].positions) - expected[i].second).cwiseAbs().maxCoeff(), 1e-12) << "point " << i;
    if (i > 0) {
      EXPECT_GT(whole.points[i].time_from_start, whole.points[i - 1].time_from_start) << "point " << i;
    }
  }
  // Where the trajectory says the robot is, it is on the plan's timed path: half way through
  // step 0, as the time parameterisation puts it.
  const execution::TimedPath step0 = execution::parameterize(plan.steps[0].path, limits);
  Eigen::VectorXd q_half;
  step0.evaluate(0.5 * step0.duration(), q_half);
  const auto half = std::min_element(whole.points.begin(), whole.points.end(), [&](const auto& a, const auto& b) {
    return std::abs(a.time_from_start.toSec() - 0.5 * step0.duration()) <
           std::abs(b.time_from_start.toSec() - 0.5 * step0.duration());
  });
  // Sampled every 50 ms: the nearest point is within 25 ms, at most 1 rad/s x 25 ms away.
  EXPECT_LT((vector(half->positions) - q_half).cwiseAbs().maxCoeff(), 0.025 + 1e-9);
  EXPECT_NEAR(whole.points.back().time_from_start.toSec(), total, 1e-9);
  EXPECT_LT((vector(whole.points.back().positions) - plan.steps.back().path.back()).cwiseAbs().maxCoeff(), 1e-12);

  // What RViz's MoveIt display replays: the robot by its URDF name, a trajectory per step.
  const auto displays = read<moveit_msgs::DisplayTrajectory>(file, execution::kBagDisplayTopic);
  ASSERT_EQ(displays.size(), 1u);
  const auto& display = displays.front();
  EXPECT_EQ(display.model_id, robot.name());
  EXPECT_FALSE(display.model_id.empty());
  ASSERT_EQ(display.trajectory.size(), plan.steps.size());
  for (std::size_t k = 0; k < plan.steps.size(); ++k) {
    const auto& points = display.trajectory[k].joint_trajectory.points;
    ASSERT_GE(points.size(), 2u) << "step " << k;
    EXPECT_LT((vector(points.front().positions) - plan.steps[k].path.front()).cwiseAbs().maxCoeff(), 1e-12)
        << "step " << k;
    EXPECT_LT((vector(points.back().positions) - plan.steps[k].path.back()).cwiseAbs().maxCoeff(), 1e-12)
        << "step " << k;
  }
  EXPECT_LT(
      (vector(display.trajectory_start.joint_state.position) - plan.steps.front().path.front()).cwiseAbs().maxCoeff(),
      1e-12);

  // The object's path, in WAIST, and where it starts and ends.
  const auto markers = read<visualization_msgs::MarkerArray>(file, execution::kBagObjectTopic);
  ASSERT_EQ(markers.size(), 1u);
  ASSERT_EQ(markers.front().markers.size(), 3u);
  const auto& line = markers.front().markers[0];
  EXPECT_EQ(line.header.frame_id, "WAIST");
  EXPECT_EQ(line.type, visualization_msgs::Marker::LINE_STRIP);
  ASSERT_EQ(line.points.size(), object_path.size());
  for (std::size_t i = 0; i < object_path.size(); ++i) {
    EXPECT_EQ(line.points[i].x, object_path[i].x());
    EXPECT_EQ(line.points[i].z, object_path[i].z());
  }
  EXPECT_EQ(markers.front().markers[2].pose.position.y, object_path.back().y());
}

TEST_F(BagExport, APlanThatFailsTheMotionCheckWritesNothing) {
  const fs::path file = folder_ / "never.bag";
  EXPECT_THROW(execution::writePlanBag(file, MotionChecker(hironx(), nullptr), selfCollidingPlan(*hironx()),
                                       execution::timingLimits(*hironx()), {}),
               execution::ControllerError);
  EXPECT_FALSE(fs::exists(file));
  EXPECT_TRUE(fs::is_empty(folder_));
}

TEST_F(BagExport, AFileThatCannotBeWrittenIsAnInputError) {
  const fs::path file = folder_ / "no_such_folder" / "plan.bag";
  EXPECT_THROW(execution::writePlanBag(file, MotionChecker(hironx(), nullptr), rightPickAndPlace(*hironx()),
                                       execution::timingLimits(*hironx()), {}),
               geometry::InputError);
  EXPECT_TRUE(fs::is_empty(folder_));
}

}  // namespace
}  // namespace cellplan::test
