// The robot self-filter (perception/robot_filter.h). Known answers on a synthetic robot with
// every shape kind: points inside a link and within the padding go, points just beyond it stay.
// Against the recorder's ground truth: the readings a frame has of the robot (its links cast
// alone into the frame's camera) are the ones removed. And perception end to end: no obstacle and
// no support surface on the robot with the filter, some without it, on the default recordings
// (the robot parked at "off", its chest in view) and on one rendered here at the named pose
// "initial" (its hands over the cage and the box).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <numbers>
#include <sstream>

#include "geometry/collision_world.h"
#include "geometry/errors.h"
#include "geometry/file_io.h"
#include "perception/cloud_ops.h"
#include "perception/perceive.h"
#include "perception_test_support.h"
#include "recorder/ray_caster.h"
#include "recorder/recording.h"
#include "test_support.h"

namespace cellplan::test {
namespace {

namespace fs = std::filesystem;
using geometry::Pose;
using perception::PointCloud;

constexpr double kPadding = 0.02;
// Points this far short of or past the padding: far above float round-off at a metre (1e-7 m).
constexpr double kStep = 0.001;

Pose at(const Eigen::Vector3d& p, const Eigen::Matrix3d& R = Eigen::Matrix3d::Identity()) {
  Pose T = Pose::Identity();
  T.linear() = R;
  T.translation() = p;
  return T;
}

// A robot with one of each shape on its base, each turned off the axes so that the shape frames
// matter, and an arm (a box) on a revolute joint about z at (0, 1, 0).
std::shared_ptr<const geometry::RobotModel> shapesRobot() {
  static const auto robot = [] {
    geometry::RobotDescription d;
    d.name = "shapes";
    d.source = "the test's synthetic robot";
    const Eigen::Matrix3d turned = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
    auto cube = std::make_shared<geometry::TriangleMesh>(geometry::triangulated(geometry::Box{{0.1, 0.1, 0.1}}));
    d.links.push_back({"base",
                       {{geometry::Box{{0.2, 0.1, 0.06}}, at({0, 0, 0}, turned)},
                        {geometry::Sphere{0.05}, at({0.5, 0, 0})},
                        {geometry::Cylinder{0.04, 0.2}, at({1.0, 0, 0}, turned)},
                        {geometry::Capsule{0.03, 0.1}, at({1.5, 0, 0}, turned)},
                        {geometry::Mesh{cube, false}, at({2.0, 0, 0}, turned)}}});
    d.links.push_back({"arm", {{geometry::Box{{0.3, 0.04, 0.04}}, at({0.15, 0, 0})}}});
    geometry::RobotDescription::Joint swing;
    swing.name = "swing";
    swing.type = geometry::JointType::kRevolute;
    swing.parent = "base";
    swing.child = "arm";
    swing.T_parent_joint = at({0, 1, 0});
    swing.axis = Eigen::Vector3d::UnitZ();
    swing.limits = {-std::numbers::pi, std::numbers::pi, 1.0, 1.0};
    d.joints.push_back(swing);
    return std::make_shared<const geometry::RobotModel>(d);
  }();
  return robot;
}

// Whether the filter takes p (in the robot's root frame) at q.
bool removed(const perception::RobotFilter& filter, const Eigen::Vector3d& p, const Eigen::VectorXd& q) {
  PointCloud cloud;
  cloud.points = {p.cast<float>()};
  cloud.width = 1;
  std::size_t n = 0;
  const PointCloud kept = filter.withoutRobot(cloud, q, &n);
  EXPECT_EQ(kept.size() + n, 1u);
  return n == 1;
}

// Per point of the cloud, whether the filter takes it (its index rides along as the label).
std::vector<bool> takenBy(const perception::RobotFilter& filter, PointCloud cloud, const Eigen::VectorXd& q) {
  cloud.labels.resize(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) cloud.labels[i] = static_cast<std::uint32_t>(i);
  std::vector<bool> taken(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) taken[i] = cloud.points[i].allFinite();
  for (const std::uint32_t kept : filter.withoutRobot(cloud, q).labels) taken[kept] = false;
  return taken;
}

// The points at distance d - kStep (taken) and d + kStep (kept) along a unit direction from a
// point of the surface, in the shape frame T.
void expectEdgeAt(const perception::RobotFilter& filter, const Pose& T, const Eigen::Vector3d& on_surface,
                  const Eigen::Vector3d& out, double d, const std::string& what) {
  const Eigen::VectorXd q = Eigen::VectorXd::Zero(1);
  EXPECT_TRUE(removed(filter, T * (on_surface + (d - kStep) * out.normalized()), q)) << what << ": inside the padding";
  EXPECT_FALSE(removed(filter, T * (on_surface + (d + kStep) * out.normalized()), q)) << what << ": beyond the padding";
}

TEST(RobotFilter, TakesWhatIsWithinThePaddingOfEachShapeAndKeepsWhatIsBeyond) {
  const auto robot = shapesRobot();
  const auto& shapes = robot->link(robot->linkNamed("base")).collision;
  for (const double padding : {kPadding, 0.0}) {
    const perception::RobotFilter filter(robot, padding);
    const Eigen::VectorXd q = Eigen::VectorXd::Zero(1);
    for (const auto& s : shapes)
      EXPECT_TRUE(removed(filter, s.pose.translation(), q)) << describe(s.geometry) << ": its centre";
    const std::string p = " (padding " + std::to_string(padding) + ")";
    // Box 0.2 x 0.1 x 0.06: a face, an edge, a corner (the exact distance: a sphere's arc there).
    expectEdgeAt(filter, shapes[0].pose, {0.1, 0, 0}, {1, 0, 0}, padding, "box face" + p);
    expectEdgeAt(filter, shapes[0].pose, {0, 0.05, 0.03}, {0, 1, 1}, padding, "box edge" + p);
    expectEdgeAt(filter, shapes[0].pose, {0.1, -0.05, 0.03}, {1, -1, 1}, padding, "box corner" + p);
    expectEdgeAt(filter, shapes[1].pose, Eigen::Vector3d(1, -2, 2).normalized() * 0.05, {1, -2, 2}, padding,
                 "sphere" + p);
    // Cylinder r 0.04, 0.2 long: its side, its end, the rim between.
    expectEdgeAt(filter, shapes[2].pose, {0, 0.04, 0.05}, {0, 1, 0}, padding, "cylinder side" + p);
    expectEdgeAt(filter, shapes[2].pose, {0.01, 0.01, -0.1}, {0, 0, -1}, padding, "cylinder end" + p);
    expectEdgeAt(filter, shapes[2].pose, {0.04, 0, 0.1}, {1, 0, 1}, padding, "cylinder rim" + p);
    // Capsule r 0.03, 0.1 between the hemispheres' centres: its side and the tip of a cap.
    expectEdgeAt(filter, shapes[3].pose, {-0.03, 0, 0.02}, {-1, 0, 0}, padding, "capsule side" + p);
    expectEdgeAt(filter, shapes[3].pose, {0, 0, 0.08}, {0, 0, 1}, padding, "capsule cap" + p);
    expectEdgeAt(filter, shapes[3].pose, Eigen::Vector3d(0, 0, 0.05) + 0.03 * Eigen::Vector3d(0, 1, 1).normalized(),
                 {0, 1, 1}, padding, "capsule cap's slope" + p);
    // A 10 cm cube as a mesh: over its faces the distance is exact.
    expectEdgeAt(filter, shapes[4].pose, {0.05, 0.01, -0.02}, {1, 0, 0}, padding, "mesh face" + p);
    expectEdgeAt(filter, shapes[4].pose, {0.02, 0.03, 0.05}, {0, 0, 1}, padding, "mesh face" + p);
  }
}

TEST(RobotFilter, AMeshsEdgesGrowSharpRemovingALittleMoreNeverLess) {
  // Out from a cube's edge, the face planes of a hull say 1/sqrt(2) of the true distance: a point
  // 1.3 paddings out is taken, as documented; 1.5 (beyond sqrt(2)) is kept.
  const auto robot = shapesRobot();
  const Pose T = robot->link(robot->linkNamed("base")).collision[4].pose;
  const perception::RobotFilter filter(robot, kPadding);
  const Eigen::Vector3d edge(0.05, 0.0, 0.05), out = Eigen::Vector3d(1, 0, 1).normalized();
  EXPECT_TRUE(removed(filter, T * (edge + 1.3 * kPadding * out), Eigen::VectorXd::Zero(1)));
  EXPECT_FALSE(removed(filter, T * (edge + 1.5 * kPadding * out), Eigen::VectorXd::Zero(1)));
}

TEST(RobotFilter, LinksMoveWithTheirJoints) {
  const perception::RobotFilter filter(shapesRobot(), kPadding);
  const Eigen::VectorXd straight = Eigen::VectorXd::Zero(1),
                        turned = Eigen::VectorXd::Constant(1, std::numbers::pi / 2);
  // The arm's box runs 0.3 m along the joint frame's x from (0, 1, 0): along the base's x at 0,
  // along its y at pi/2.
  EXPECT_TRUE(removed(filter, {0.25, 1.0, 0.0}, straight));
  EXPECT_FALSE(removed(filter, {0.25, 1.0, 0.0}, turned));
  EXPECT_TRUE(removed(filter, {0.0, 1.25, 0.0}, turned));
  EXPECT_FALSE(removed(filter, {0.0, 1.25, 0.0}, straight));
}

TEST(RobotFilter, KeepsNormalsAndLabelsWithTheirPointsAndDropsMissingOnes) {
  const perception::RobotFilter filter(shapesRobot(), kPadding);
  PointCloud cloud;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  cloud.points = {{0.5f, 0, 0}, {3, 3, 3}, {nan, nan, nan}, {0.5f, 0.5f, 0.5f}};
  cloud.normals = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0, 0, -1}};
  cloud.labels = {1, 2, 3, 4};
  cloud.width = 2, cloud.height = 2;
  std::size_t n = 0;
  const PointCloud kept = filter.withoutRobot(cloud, Eigen::VectorXd::Zero(1), &n);
  EXPECT_EQ(n, 1u);  // the sphere's centre; the NaN is no reading, not the robot's
  ASSERT_EQ(kept.size(), 2u);
  EXPECT_EQ(kept.labels, (std::vector<std::uint32_t>{2, 4}));
  EXPECT_EQ(kept.normals[1], Eigen::Vector3f(0, 0, -1));
  EXPECT_FALSE(kept.organised());
}

TEST(RobotFilter, RefusesAPaddingOutOfRange) {
  for (const double padding : {-0.01, 0.5, std::numeric_limits<double>::quiet_NaN()}) {
    try {
      perception::RobotFilter filter(shapesRobot(), padding);
      ADD_FAILURE() << "padding " << padding << " accepted";
    } catch (const geometry::InputError& e) {
      EXPECT_NE(std::string(e.what()).find("robot filter padding"), std::string::npos) << e.what();
    }
  }
}

TEST(RobotFilter, HiroNXsWristIsWhereForwardKinematicsPutsIt) {
  // A cross-check with geometry's FK: the right wrist link's origin (inside its box), at the pose
  // that puts it there and at one that folds the arm away.
  const auto robot = hironx();
  const perception::RobotFilter filter(robot, kPadding);
  const Eigen::VectorXd initial = robot->namedPose("initial"), off = robot->namedPose("off");
  const Eigen::Vector3d wrist = geometry::linkPose(*robot, robot->linkNamed("RARM_JOINT5_Link"), initial).translation();
  EXPECT_TRUE(removed(filter, wrist, initial));
  EXPECT_FALSE(removed(filter, wrist, off));
}

// ---- on recordings ------------------------------------------------------------------------

perception::PerceptionOptions withFilter(bool on) {
  perception::PerceptionOptions options;
  if (on) options.robot_filter.robot = hironx();
  return options;
}

// What of the perceived cell is on the robot at q, by FCL (geometry's collision world, not the
// filter's own distances): obstacles a link collides with, and support surfaces with a corner
// within 5 mm (the fusion voxel) of a link.
struct OnTheRobot {
  std::vector<std::string> obstacles;
  std::vector<std::string> surfaces;
};

OnTheRobot onTheRobot(const geometry::Scene& scene, const Eigen::VectorXd& q) {
  OnTheRobot out;
  const geometry::CollisionWorld world(hironx(), geometry::environmentOf(scene));
  geometry::CollisionData data(world);
  geometry::CollisionRequest request;
  request.self = false, request.all_pairs = true;
  for (const auto& pair : geometry::checkCollision(world, data, q, {}, request).pairs) {
    const std::string& name = hironx()->findLink(pair.body_a) ? pair.body_b : pair.body_a;
    if (std::find(out.obstacles.begin(), out.obstacles.end(), name) == out.obstacles.end())
      out.obstacles.push_back(name);
  }
  const geometry::CollisionGeometry corner({{geometry::Sphere{0.005}, Pose::Identity()}});
  const geometry::KinematicsData& links = data.kinematics();
  for (const auto& s : scene.support_surfaces) {
    const bool on = std::any_of(s.polygon.begin(), s.polygon.end(), [&](const Eigen::Vector3d& p) {
      for (std::size_t l = 0; l < hironx()->links().size(); ++l) {
        const auto& shapes = hironx()->links()[l].collision;
        if (!shapes.empty() &&
            geometry::collide(corner, at(p), geometry::CollisionGeometry(shapes), links.linkPoses()[l]))
          return true;
      }
      return false;
    });
    if (on) out.surfaces.push_back(s.id);
  }
  return out;
}

std::string joined(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

// The robot filtered out, then not: nothing of the cell on the robot, then something.
void expectTheRobotFilteredOut(const fs::path& recording, const std::string& name) {
  const perception::Dataset d = perception::openDataset(recording);
  ASSERT_TRUE(d.joint_states) << recording << " has no joint_states.txt";
  const Eigen::VectorXd q = perception::jointConfigurations(*d.joint_states, *hironx()).front();
  const perception::PerceivedCell with = perception::perceive(d, withFilter(true));
  const perception::PerceivedCell without = perception::perceive(d, withFilter(false));
  const OnTheRobot on_with = onTheRobot(with.scene, q), on_without = onTheRobot(without.scene, q);
  std::printf(
      "[ %-10s ] filter on: %zu of %zu points removed as the robot (%.1f%%) in %.2f ms a frame; "
      "%zu obstacles, %zu support surfaces on the robot\n",
      name.c_str(), with.stats.points_robot, with.stats.points_in,
      100.0 * static_cast<double>(with.stats.points_robot) / static_cast<double>(with.stats.points_in),
      1e3 * with.stats.seconds_robot_filter / static_cast<double>(d.frames.size()), on_with.obstacles.size(),
      on_with.surfaces.size());
  std::printf("[ %-10s ] filter off: %zu obstacles (%s) and %zu support surfaces (%s) on the robot\n", name.c_str(),
              on_without.obstacles.size(), joined(on_without.obstacles).c_str(), on_without.surfaces.size(),
              joined(on_without.surfaces).c_str());
  EXPECT_TRUE(on_with.obstacles.empty()) << name << ": " << joined(on_with.obstacles);
  EXPECT_TRUE(on_with.surfaces.empty()) << name << ": " << joined(on_with.surfaces);
  EXPECT_FALSE(on_without.obstacles.empty()) << name << ": the recording shows no robot, so this test proves nothing";
  EXPECT_FALSE(on_without.surfaces.empty()) << name;
  EXPECT_NE(with.notes.front().find("joint_states.txt"), std::string::npos) << with.notes.front();
  EXPECT_NE(without.notes.front().find("no robot filter"), std::string::npos) << without.notes.front();
  // The cell is still there: the table at its height.
  ASSERT_FALSE(with.scene.support_surfaces.empty());
  EXPECT_NEAR(with.scene.support_surfaces.front().height, -0.2, 0.005);
}

class DefaultRecording : public RecordingTest {};

TEST_P(DefaultRecording, NoObstacleOrSupportSurfaceOnTheRobotWithTheFilterAndSomeWithout) {
  expectTheRobotFilteredOut(dir(), GetParam());
}

TEST_P(DefaultRecording, TheReadingsOfTheRobotAreTheOnesRemoved) {
  // The recorder's ground truth of each frame: the robot's links cast alone into its camera. A
  // reading within 1 cm of that depth (3 sigma of the sensor at 1.3 m, quantisation included) is
  // of the robot, unless something of the cell is in front of it (then the reading is nearer).
  const perception::Dataset d = perception::openDataset(dir());
  const auto q = perception::jointConfigurations(*d.joint_states, *hironx());
  const perception::RobotFilter filter(hironx(), kPadding);
  std::size_t valid = 0, of_robot = 0, of_robot_kept = 0, of_cell_removed = 0;
  for (std::size_t f = 0; f < d.frames.size(); ++f) {
    const Eigen::VectorXd& q_frame = q.at(*d.frames[f].joint_state);
    const recorder::RayCaster robot_alone(recorder::robotSurfaces(*hironx(), q_frame));
    const recorder::TrueView truth = robot_alone.render(d.camera->intrinsics, *d.frames[f].camera_pose);
    const PointCloud in_camera = perception::readFrame(d, f);
    PointCloud in_waist = in_camera;
    perception::transformCloud(in_waist, *d.frames[f].camera_pose);
    const std::vector<bool> taken_by_filter = takenBy(filter, in_waist, q_frame);
    for (std::size_t i = 0; i < in_camera.size(); ++i) {
      if (!in_camera.points[i].allFinite()) continue;
      ++valid;
      const double robot_depth = truth.depth.pixels[i];
      const bool robot = robot_depth > 0 && std::abs(in_camera.points[i].z() - robot_depth) < 0.01;
      const bool taken = taken_by_filter[i];
      of_robot += robot;
      of_robot_kept += robot && !taken;
      of_cell_removed += !robot && taken;
    }
  }
  const double share = static_cast<double>(of_robot) / static_cast<double>(valid);
  std::printf("[ %-10s ] %zu of %zu readings (%.1f%%) are of the robot; %zu of them kept, %zu others removed\n",
              GetParam(), of_robot, valid, 100 * share, of_robot_kept, of_cell_removed);
  EXPECT_GE(share, 0.03) << "the robot barely shows in the recording";
  EXPECT_EQ(of_robot_kept, 0u);
  // What else goes: readings within 2 cm of a link that are not on it (the robot's depth edges
  // are a pixel wide without readings, so only near-grazing surfaces behind it): under 0.1 %.
  EXPECT_LT(static_cast<double>(of_cell_removed), 1e-3 * static_cast<double>(valid));
}

INSTANTIATE_TEST_SUITE_P(Recordings, DefaultRecording, ::testing::Values("paper_cell", "tray_cell"));

TEST(RobotAtInitial, TheArmsOverTheCageAndTheBoxAreFilteredOut) {
  // The paper's cell rendered as its recording is, the robot at its named pose "initial": both
  // hands hang a few centimetres over the right cage's and the left box's walls.
  const fs::path out = fs::temp_directory_path() / ("cellplan_robot_at_initial_" + std::to_string(::getpid()));
  recorder::RecordingRequest request;
  request.scene = datasetsDir() / "cells/paper_cell/scene.json";
  request.objects = {{datasetsDir() / "objects/box_5x5x10.obj", {0.28, -0.28, -0.175}, {0, std::numbers::pi / 2, 0}}};
  request.robot = recorder::RobotInCell{hironxDescription(), "initial"};
  request.output = out;
  request.sweep.frames = 4;
  std::ostringstream progress;
  recorder::record(request, progress);
  expectTheRobotFilteredOut(out, "at initial");
  fs::remove_all(out);
}

TEST(RobotFilterNotes, AnUnposedDatasetIsNotFilteredAndTheNotesSayWhy) {
  const fs::path dir = fs::temp_directory_path() / ("cellplan_unposed_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "depth");
  const fs::path source = datasetsDir() / "recordings/paper_cell";
  const perception::Dataset d = perception::openDataset(source);
  fs::copy_file(d.frames[0].file, dir / "depth/1.png");
  std::ofstream(dir / "depth.txt") << "1.0 depth/1.png\n";
  std::istringstream yaml(geometry::readTextFile(source / "camera.yaml"));
  std::ofstream camera(dir / "camera.yaml");
  for (std::string line; std::getline(yaml, line);)
    if (!line.starts_with("camera_pose")) camera << line << "\n";
  camera.close();
  const perception::PerceivedCell cell = perception::perceive(perception::openDataset(dir), withFilter(true));
  EXPECT_EQ(cell.scene.frame, "camera");
  EXPECT_EQ(cell.stats.points_robot, 0u);
  EXPECT_NE(cell.notes.front().find("the robot filter did not run: with no camera pose in WAIST"), std::string::npos)
      << cell.notes.front();
  fs::remove_all(dir);
}

TEST(RobotFilterNotes, WithoutJointStatesTheRobotStandsAtItsInitialPose) {
  const fs::path dir = fs::temp_directory_path() / ("cellplan_no_joints_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::copy(datasetsDir() / "recordings/paper_cell", dir, fs::copy_options::recursive);
  fs::remove(dir / "joint_states.txt");
  const perception::Dataset d = perception::openDataset(dir);
  EXPECT_FALSE(d.joint_states);
  const perception::DatasetRobotFilter filter(d, withFilter(true).robot_filter);
  EXPECT_TRUE(filter.runs());
  EXPECT_TRUE(filter.configuration(0).isApprox(hironx()->namedPose("initial")));
  EXPECT_NE(filter.note().find("no joint_states.txt with the recording: HiroNX taken at its named pose 'initial'"),
            std::string::npos)
      << filter.note();
  fs::remove_all(dir);
}

}  // namespace
}  // namespace cellplan::test
