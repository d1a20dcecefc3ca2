#include <gtest/gtest.h>

#include <fstream>
#include <set>

#include "geometry/errors.h"
#include "planning/grasp_reachability.h"
#include "planning/placement_planner.h"
#include "test_meshes.h"
#include "test_support.h"

namespace cellplan::planning {
namespace {

std::filesystem::path paperCell() { return test::datasetsDir() / "cells/paper_cell/scene.json"; }

class PaperCell : public ::testing::Test {
 protected:
  PaperCell()
      : scene_(geometry::readScene(paperCell())),
        world_(test::hironx(), geometry::environmentOf(scene_)),
        box_(loadObject(test::datasetsDir() / "objects/box_5x5x10.obj")),
        planner_(box_, stablePoses(box_), scene_, world_) {}
  geometry::Scene scene_;
  geometry::CollisionWorld world_;
  ObjectModel box_;
  PlacementPlanner planner_;
};

// Lowest point of the object over the support and the distance to every wall.
double heightAbove(const ObjectModel& object, const Placement& p, const geometry::SupportSurface& s) {
  double lowest = 1e9;
  for (const auto& v : object.hull.vertices) lowest = std::min(lowest, s.normal.dot(p.T_world_object * v) + s.offset);
  return lowest;
}

TEST_F(PaperCell, SceneIsReadWithItsSurfacesAndObstacles) {
  ASSERT_EQ(scene_.support_surfaces.size(), 2u);
  EXPECT_EQ(scene_.surface("table").height, -0.20);
  EXPECT_NEAR(scene_.surface("left_box").height, -0.19, 1e-12);
  EXPECT_EQ(scene_.obstacles.size(), 10u);
  EXPECT_THROW(scene_.surface("shelf"), geometry::InputError);
}

TEST_F(PaperCell, PlacementsInsideTheBoxRestOnItsFloorAndNeverTouchItsWalls) {
  const auto placements = planner_.onSurface(scene_.surface("left_box"));
  ASSERT_FALSE(placements.empty());
  const geometry::CollisionGeometry hull = hullGeometry(box_);
  for (const auto& p : placements) {
    EXPECT_NEAR(heightAbove(box_, p, scene_.surface("left_box")), 0.0, 1e-9);
    // Lifted 1 mm off the floor, the object touches nothing: no wall, no other obstacle.
    geometry::Pose lifted = p.T_world_object;
    lifted.translation().z() += 0.001;
    EXPECT_FALSE(geometry::collidesWithEnvironment(world_, {"box", hull, std::nullopt, lifted, {}, true}));
  }
  // The box is 16 cm inside: a 10 cm object fits lying at some yaws, standing everywhere central.
  std::set<int> poses;
  for (const auto& p : placements) poses.insert(p.stable_pose);
  EXPECT_EQ(poses.size(), 6u);
}

TEST_F(PaperCell, TablePlacementsAvoidTheCageAndTheBox) {
  const auto placements = planner_.onSurface(scene_.surface("table"));
  ASSERT_GT(placements.size(), 100u);
  int in_cage = 0;
  for (const auto& p : placements) {
    const Eigen::Vector3d c = p.T_world_object.translation();
    // Where the left box stands the table is covered: nothing goes there.
    EXPECT_FALSE(c.x() > 0.18 && c.x() < 0.38 && c.y() > 0.19 && c.y() < 0.39) << c.transpose();
    // The cage has no floor of its own: inside its walls is table, and placements go there.
    in_cage += c.x() > 0.20 && c.x() < 0.36 && c.y() > -0.36 && c.y() < -0.20;
  }
  EXPECT_GT(in_cage, 0);
}

TEST_F(PaperCell, OperatorTargetBecomesTheMatchingCandidates) {
  PlacementTarget target = parsePlacementTarget("surface=table,x=0.45,y=0.0");
  const auto any = planner_.forTarget(target);
  EXPECT_EQ(any.size(), 6u * 8u);  // every stable pose at every yaw fits in the open middle of the table
  target = parsePlacementTarget("surface=table,x=0.45,y=0.0,yaw=90,down=+z");
  const auto upside_down = planner_.forTarget(target);
  ASSERT_EQ(upside_down.size(), 1u);
  // Upside down: the object's +z points down; yaw 90: its x axis along the world's y.
  const Eigen::Matrix3d R = upside_down[0].T_world_object.linear();
  EXPECT_NEAR((R * Eigen::Vector3d::UnitZ() - Eigen::Vector3d(0, 0, -1)).norm(), 0.0, 1e-9);
  EXPECT_NEAR((R * Eigen::Vector3d::UnitX()).y(), 1.0, 1e-9);
  EXPECT_NEAR(upside_down[0].T_world_object.translation().z(), -0.20 + 0.05, 1e-9);
}

TEST_F(PaperCell, TargetOffTheSurfaceOrInAWallHasNoCandidateAndSaysWhy) {
  const PlacementTarget off = parsePlacementTarget("surface=table,x=0.74,y=0.0");
  EXPECT_TRUE(planner_.forTarget(off).empty());
  EXPECT_NE(planner_.whyNot(off).find("does not fit"), std::string::npos) << planner_.whyNot(off);
  const PlacementTarget wall = parsePlacementTarget("surface=table,x=0.365,y=-0.28");  // the cage's back wall
  EXPECT_TRUE(planner_.forTarget(wall).empty());
  EXPECT_NE(planner_.whyNot(wall).find("collide"), std::string::npos) << planner_.whyNot(wall);
}

TEST(PlacementTarget, BadSpecsAreRefusedByField) {
  for (const char* spec : {"table,x=1,y=2", "surface=table,x=1", "surface=table,x=a,y=2",
                           "surface=table,x=1,y=2,down=up", "surface=table,x=1,y=2,colour=red"}) {
    EXPECT_THROW(parsePlacementTarget(spec), geometry::InputError) << spec;
  }
}

TEST(Scene, MissingMeshAndBadFormatAreInputErrors) {
  const auto dir = std::filesystem::temp_directory_path() / ("cellplan_scene_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "bad.json") << R"({"format": "cellplan.scene", "version": 1, "support_surfaces": [],
    "obstacles": [{"id": "wall", "mesh": "wall.obj", "kind": "wall_slab"}]})";
  try {
    geometry::readScene(dir / "bad.json");
    FAIL();
  } catch (const geometry::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("obstacle 'wall'"), std::string::npos) << e.what();
  }
  std::ofstream(dir / "format.json") << R"({"format": "something", "version": 1})";
  EXPECT_THROW(geometry::readScene(dir / "format.json"), geometry::InputError);
  std::filesystem::remove_all(dir);
}

TEST_F(PaperCell, EveryReachableGraspIsCollisionFreeWithTheObjectInTheHand) {
  const GraspSet grasps = planGrasps(box_, handModel(*test::hironx(), test::hironx()->armNamed("right")));
  // The object lying in the middle of the cage, and standing in the open middle of the table.
  std::vector<Placement> placements =
      planner_.forTarget(parsePlacementTarget("surface=table,x=0.28,y=-0.28,yaw=0,down=+x"));
  const auto middle = planner_.forTarget(parsePlacementTarget("surface=table,x=0.30,y=-0.05,yaw=0,down=-z"));
  placements.insert(placements.end(), middle.begin(), middle.end());
  ASSERT_EQ(placements.size(), 2u);
  for (std::size_t i = 0; i < placements.size(); ++i) placements[i].id = static_cast<int>(i);
  const auto reach = reachableGrasps(world_, box_, grasps.grasps, placements);
  ASSERT_FALSE(reach.empty());
  geometry::CollisionData data(world_);
  const geometry::CollisionGeometry object({{geometry::Mesh{box_.mesh, false}, geometry::Pose::Identity()}});
  int right_in_cage = 0;
  for (const auto& r : reach) {
    const Grasp& g = grasps.grasps[static_cast<std::size_t>(r.grasp)];
    const geometry::Pose T_object_tcp = r.flipped ? g.flippedTcp() : g.T_object_tcp;
    const geometry::Arm& arm = test::hironx()->armNamed(r.arm);
    // The TCP is where the grasp puts it.
    const geometry::Pose T = geometry::tcpPose(*test::hironx(), arm, r.q_grasp);
    const geometry::Pose expected = placements[static_cast<std::size_t>(r.placement)].T_world_object * T_object_tcp;
    EXPECT_LT((T.translation() - expected.translation()).norm(), 1e-6);
    if (r.arm == "right") {
      const HandModel right = handModel(*test::hironx(), arm);
      EXPECT_FALSE(
          geometry::checkCollision(world_, data, r.q_grasp, {heldObject(box_, object, right, T_object_tcp)}).collision);
      right_in_cage += r.placement == 0;
    }
  }
  EXPECT_GT(right_in_cage, 0) << "the right hand reaches into its cage";
}

}  // namespace
}  // namespace cellplan::planning
