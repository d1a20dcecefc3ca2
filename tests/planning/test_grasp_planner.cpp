#include <gtest/gtest.h>

#include "geometry/collision_world.h"
#include "planning/grasp_planner.h"
#include "test_meshes.h"
#include "test_support.h"

namespace cellplan::planning {
namespace {

HandModel rightHand() { return handModel(*test::hironx(), test::hironx()->armNamed("right")); }

TEST(HandModel, HironxHandIsReadFromTheRobotModel) {
  const HandModel hand = rightHand();
  EXPECT_NEAR(hand.max_opening, 0.10, 1e-12);  // 0-100 mm as commanded
  // Pads 5 cm along the approach, 2 cm across, ending 1.5 cm beyond the TCP.
  EXPECT_NEAR(hand.pad_z_max - hand.pad_z_min, 0.05, 1e-9);
  EXPECT_NEAR(hand.pad_x_max - hand.pad_x_min, 0.02, 1e-9);
  EXPECT_NEAR(hand.pad_z_max, 0.015, 1e-9);
  EXPECT_EQ(hand.links.size(), 3u);  // palm and two fingers
}

TEST(GraspPlanner, TallBoxGetsManyDistinctGraspsAllWithinTheStroke) {
  const ObjectModel box = makeObject("box", test::boxMesh({0.05, 0.05, 0.10}));
  const HandModel hand = rightHand();
  const GraspSet set = planGrasps(box, hand);
  EXPECT_GE(set.grasps.size(), 24u);
  const geometry::CollisionGeometry object({{geometry::Mesh{box.mesh, false}, geometry::Pose::Identity()}});
  for (const auto& g : set.grasps) {
    EXPECT_GT(g.width, 0.0);
    EXPECT_LE(g.width, hand.max_opening);
    // Only the 5 cm faces fit between the fingers; the 10 cm length does not leave room to open.
    EXPECT_NEAR(g.width, 0.05, 1e-9);
    EXPECT_GE(g.contact_area, 1e-4);
    EXPECT_GE(g.score, 0.0);
    EXPECT_LE(g.score, 1.0);
    // The closing axis is a box axis, the approach perpendicular to it.
    EXPECT_NEAR(
        std::abs(g.T_object_tcp.linear().col(1).maxCoeff()) + std::abs(g.T_object_tcp.linear().col(1).minCoeff()), 1.0,
        1e-9);
    EXPECT_NEAR(g.approach().dot(g.T_object_tcp.linear().col(1)), 0.0, 1e-12);
    // The hand at the grasp, fingers at the faces, does not cut into the box.
    EXPECT_FALSE(geometry::collide(geometry::CollisionGeometry(hand.shapes(g.width)), g.T_object_tcp, object,
                                   geometry::Pose::Identity()));
  }
  // Distinct: no two grasps the same, nor the same with the fingers swapped.
  for (std::size_t a = 0; a < set.grasps.size(); ++a) {
    for (std::size_t b = a + 1; b < set.grasps.size(); ++b) {
      for (const auto& T : {set.grasps[b].T_object_tcp, set.grasps[b].flippedTcp()}) {
        const bool same = (set.grasps[a].T_object_tcp.translation() - T.translation()).norm() < 1e-3 &&
                          geometry::rotationDistance(set.grasps[a].T_object_tcp.linear(), T.linear()) < 1e-3;
        EXPECT_FALSE(same) << a << " and " << b;
      }
    }
  }
  // Best first.
  for (std::size_t i = 1; i < set.grasps.size(); ++i) EXPECT_GE(set.grasps[i - 1].score, set.grasps[i].score);
}

TEST(GraspPlanner, ObjectWiderThanTheStrokeHasNoGrasp) {
  const ObjectModel wide = makeObject("wide", test::boxMesh({0.12, 0.12, 0.12}));
  EXPECT_TRUE(planGrasps(wide, rightHand()).grasps.empty());
}

TEST(GraspPlanner, CylinderIsHeldAcrossItsSideAndBetweenItsEnds) {
  // A 6 cm x 8 cm cylinder of 64 facets: the side's facets merge into opposing patches.
  const ObjectModel can = makeObject("can", test::cylinderMesh(0.03, 0.08, 64));
  const GraspSet set = planGrasps(can, rightHand());
  int across_side = 0, between_ends = 0;
  for (const auto& g : set.grasps) {
    const Eigen::Vector3d axis = g.T_object_tcp.linear().col(1);
    across_side += std::abs(axis.z()) < 0.1;
    between_ends += std::abs(axis.z()) > 0.99;
  }
  EXPECT_GT(across_side, 0);
  EXPECT_GT(between_ends, 0);
}

}  // namespace
}  // namespace cellplan::planning
