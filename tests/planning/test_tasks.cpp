// The tasks in datasets/tasks/ against the default cell: do they say what their names say?

#include <gtest/gtest.h>

#include <fstream>
#include <set>

#include "geometry/errors.h"
#include "geometry/robot_loader.h"
#include "geometry/scene.h"
#include "planning/grasp_reachability.h"
#include "planning/task.h"
#include "test_support.h"

namespace cellplan::planning {
namespace {

std::filesystem::path taskFile(const std::string& name) { return test::datasetsDir() / "tasks" / (name + ".json"); }

struct TaskCell {
  explicit TaskCell(const std::string& name)
      : task(readTask(taskFile(name))),
        robot(geometry::loadRobot(task.robot)),
        scene(geometry::readScene(task.scene)),
        world(robot, geometry::environmentOf(scene)),
        object(loadObject(task.object_mesh, task.object)),
        planner(object, stablePoses(object), scene, world),
        grasps(planGrasps(object, handModel(*robot, robot->armNamed("right"))).grasps) {}

  // Which arms reach the object at these placements (any grasp, either finger order).
  std::set<std::string> armsReaching(std::vector<Placement> placements) const {
    for (std::size_t i = 0; i < placements.size(); ++i) placements[i].id = static_cast<int>(i);
    std::set<std::string> arms;
    for (const auto& r : reachableGrasps(world, object, grasps, placements)) arms.insert(r.arm);
    return arms;
  }
  Placement initial() const { return {0, "", 0, 0.0, task.initial_pose}; }

  Task task;
  std::shared_ptr<const geometry::RobotModel> robot;
  geometry::Scene scene;
  geometry::CollisionWorld world;
  ObjectModel object;
  PlacementPlanner planner;
  std::vector<Grasp> grasps;
};

class EveryTask : public ::testing::TestWithParam<std::string> {};

TEST_P(EveryTask, ObjectStartsRestingOnASupportSurfaceClearOfTheCell) {
  const TaskCell cell(GetParam());
  double lowest = 1e9;
  for (const auto& v : cell.object.hull.vertices) lowest = std::min(lowest, (cell.task.initial_pose * v).z());
  bool on_a_surface = false;
  for (const auto& s : cell.scene.support_surfaces) on_a_surface = on_a_surface || std::abs(lowest - s.height) < 1e-6;
  EXPECT_TRUE(on_a_surface) << "lowest point at z = " << lowest;
  const geometry::CollisionGeometry hull = hullGeometry(cell.object);
  geometry::Pose lifted = cell.task.initial_pose;
  lifted.translation().z() += 0.001;
  EXPECT_FALSE(geometry::collidesWithEnvironment(cell.world, {"object", hull, std::nullopt, lifted, {}, true}));
}

INSTANTIATE_TEST_SUITE_P(Tasks, EveryTask,
                         ::testing::Values("task1_right_cage_to_table", "task2_right_cage_to_left_box",
                                           "task3_tray_to_box_upside_down", "task4_tray_to_shelf",
                                           "task5_heavy_box_across_table", "task6_bar_end_for_end",
                                           "task_bimanual_one_arm_cannot_reach", "task_unreachable_target",
                                           "task_target_in_collision"));

TEST(Tasks, Task1TheRightHandReachesTheObjectInItsCageAndTheTarget) {
  const TaskCell cell("task1_right_cage_to_table");
  EXPECT_TRUE(cell.armsReaching({cell.initial()}).count("right"));
  const auto targets = cell.planner.forTarget(*cell.task.target);
  ASSERT_FALSE(targets.empty());
  EXPECT_TRUE(cell.armsReaching(targets).count("right"));
}

TEST(Tasks, Task2OnlyTheLeftHandReachesTheBoxSoTheObjectMustChangeHands) {
  const TaskCell cell("task2_right_cage_to_left_box");
  const auto at_start = cell.armsReaching({cell.initial()});
  EXPECT_TRUE(at_start.count("right"));
  EXPECT_FALSE(at_start.count("left"));
  const auto targets = cell.planner.forTarget(*cell.task.target);
  ASSERT_FALSE(targets.empty());
  const auto at_target = cell.armsReaching(targets);
  EXPECT_TRUE(at_target.count("left"));
  EXPECT_FALSE(at_target.count("right"));
}

TEST(Tasks, Task3UpsideDownPlacementsExistInTheBox) {
  const TaskCell cell("task3_tray_to_box_upside_down");
  const auto targets = cell.planner.forTarget(*cell.task.target);
  ASSERT_FALSE(targets.empty());
  for (const auto& p : targets) EXPECT_NEAR((p.T_world_object.linear() * Eigen::Vector3d::UnitZ()).z(), -1.0, 1e-9);
}

TEST(Tasks, UnreachableTargetFitsButNoHandReachesIt) {
  const TaskCell cell("task_unreachable_target");
  const auto targets = cell.planner.forTarget(*cell.task.target);
  ASSERT_FALSE(targets.empty());
  EXPECT_TRUE(cell.armsReaching(targets).empty());
}

TEST(Tasks, TargetInCollisionHasNoPlacementAndSaysWhy) {
  const TaskCell cell("task_target_in_collision");
  EXPECT_TRUE(cell.planner.forTarget(*cell.task.target).empty());
  EXPECT_NE(cell.planner.whyNot(*cell.task.target).find("collide"), std::string::npos);
}

TEST(Tasks, BadTaskFilesNameTheField) {
  const auto dir = std::filesystem::temp_directory_path() / ("cellplan_task_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "t.json") << R"({"format": "cellplan.task", "version": 1, "scene": "s.json", "robot": "r.json",
    "object": {"mesh": "o.obj"}, "initial_pose": {"xyz": [0, 0], "rpy": [0, 0, 0]}, "target": {"surface": "table", "point": [0, 0]}})";
  try {
    readTask(dir / "t.json");
    FAIL();
  } catch (const geometry::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("initial_pose"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

TEST(Tasks, NumbersOutOfRangeAreRefusedByName) {
  const auto dir = std::filesystem::temp_directory_path() / ("cellplan_task_numbers_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto error = [&](const std::string& object, const std::string& pose,
                         const std::string& options) -> std::string {
    std::ofstream(dir / "t.json", std::ios::trunc)
        << R"({"format": "cellplan.task", "version": 1, "scene": "s.json", "robot": "r.json",
      "object": )"
        << object << R"(, "initial_pose": )" << pose
        << R"(, "target": {"surface": "table", "point": [0, 0]}, "options": )" << options << "}";
    try {
      readTask(dir / "t.json");
      return "";
    } catch (const geometry::InputError& e) {
      return e.what();
    }
  };
  const std::string object = R"({"mesh": "o.obj"})", pose = R"({"xyz": [0, 0, 0], "rpy": [0, 0, 0]})", options = "{}";
  EXPECT_EQ(error(object, pose, options), "");
  EXPECT_NE(error(R"({"mesh": "o.obj", "mass": -1})", pose, options).find("mass (kg): -1 is not a finite number"),
            std::string::npos);
  EXPECT_NE(error(R"({"mesh": "o.obj", "scale": 0})", pose, options).find("scale: 0 is not"), std::string::npos);
  EXPECT_NE(error(object, R"({"xyz": [1e300, 0, 0], "rpy": [0, 0, 0]})", options).find("initial_pose.xyz"),
            std::string::npos);
  EXPECT_NE(error(object, pose, R"({"time_limit": -5})").find("time_limit (s): -5 is not"), std::string::npos);
  EXPECT_NE(error(object, pose, R"({"seed": -1})").find("seed must be a whole number"), std::string::npos);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace cellplan::planning
