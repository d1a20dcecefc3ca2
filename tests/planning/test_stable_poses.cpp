#include <gtest/gtest.h>

#include "planning/stable_poses.h"
#include "test_meshes.h"

namespace cellplan::planning {
namespace {

std::vector<StablePose> posesOf(const geometry::TriangleMesh& mesh) { return stablePoses(makeObject("object", mesh)); }

TEST(StablePoses, CubeRestsOnEachOfItsSixFacesEquallyWell) {
  const auto poses = posesOf(test::boxMesh({0.05, 0.05, 0.05}));
  ASSERT_EQ(poses.size(), 6u);
  for (const auto& p : poses) {
    EXPECT_NEAR(p.margin, 0.025, 1e-9);
    EXPECT_NEAR(p.tip_angle, std::numbers::pi / 4, 1e-9);  // tips about an edge at 45 degrees
    EXPECT_FALSE(p.less_stable);
  }
}

TEST(StablePoses, TallBoxHasSixFacesWithItsSmallEndsFlaggedLessStable) {
  const auto poses = posesOf(test::boxMesh({0.05, 0.05, 0.10}));
  ASSERT_EQ(poses.size(), 6u);
  int ends = 0;
  for (const auto& p : poses) {
    const bool end = std::abs(p.face_normal.z()) > 0.99;
    ends += end;
    EXPECT_EQ(p.less_stable, end) << p.face_normal.transpose();
    // Standing on an end the centre of mass is 5 cm up over a 2.5 cm margin: atan(0.5) = 26.6 deg.
    EXPECT_NEAR(p.tip_angle, end ? std::atan(0.5) : std::numbers::pi / 4, 1e-9);
  }
  EXPECT_EQ(ends, 2);
  EXPECT_GT(poses.front().tip_angle, poses.back().tip_angle);  // most stable first
}

TEST(StablePoses, LShapedObjectRestsOnlyWhereItsCentreOfMassIsSupported) {
  // An L, 2 cm thick: a 10 x 2 cm bar along x and a 2 x 8 cm bar up from its end at x = 0. Its
  // centre of mass is at (3.2, 3.2) cm. The hull has 7 faces: the two caps, the long sides x = 0
  // and y = 0, the diagonal across the notch, and the 2 cm ends x = 0.10 and y = 0.10, onto which
  // the centre of mass does not project: it would fall over. 5 stable poses.
  const std::vector<Eigen::Vector2d> L{{0.02, 0.02}, {0.02, 0.10}, {0.0, 0.10}, {0.0, 0.0}, {0.10, 0.0}, {0.10, 0.02}};
  const ObjectModel object = makeObject("L", test::prismMesh(L, 0.02));
  EXPECT_NEAR(object.mass.center_of_mass.x(), 0.116 / 3.6, 1e-9);
  const auto poses = stablePoses(object);
  ASSERT_EQ(poses.size(), 5u);
  for (const auto& p : poses) {
    EXPECT_FALSE(p.face_normal.isApprox(Eigen::Vector3d::UnitX(), 1e-6));
    EXPECT_FALSE(p.face_normal.isApprox(Eigen::Vector3d::UnitY(), 1e-6));
    EXPECT_TRUE(geometry::contains(p.footprint, Eigen::Vector2d::Zero()));
  }
  // On the diagonal it rests on its two tips: the centre of mass is 3.9 cm above that face with
  // a 1 cm margin, 14 degrees from tipping: stable, but less so.
  const auto diagonal = std::find_if(poses.begin(), poses.end(), [](const StablePose& p) {
    return p.face_normal.isApprox(Eigen::Vector3d(1, 1, 0).normalized(), 1e-6);
  });
  ASSERT_NE(diagonal, poses.end());
  EXPECT_NEAR(diagonal->margin, 0.01, 1e-9);
  EXPECT_TRUE(diagonal->less_stable);
}

TEST(StablePoses, CylinderRestsOnItsEndsButRollsOnItsSide) {
  const auto poses = posesOf(test::cylinderMesh(0.03, 0.12, 64));
  ASSERT_EQ(poses.size(), 2u);
  for (const auto& p : poses) EXPECT_GT(std::abs(p.face_normal.z()), 0.999);
}

TEST(StablePoses, RestingPoseHasTheFaceOnTheSupportAndTheCentreOfMassAboveTheOrigin) {
  const ObjectModel object = makeObject("box", test::boxMesh({0.04, 0.06, 0.10}));
  for (const auto& p : stablePoses(object)) {
    const geometry::Pose& T = p.T_support_object;
    double lowest = 1.0;
    for (const auto& v : object.hull.vertices) lowest = std::min(lowest, (T * v).z());
    EXPECT_NEAR(lowest, 0.0, 1e-12);
    const Eigen::Vector3d com = T * object.mass.center_of_mass;
    EXPECT_NEAR(com.x(), 0.0, 1e-12);
    EXPECT_NEAR(com.y(), 0.0, 1e-12);
    EXPECT_NEAR((T.linear() * p.face_normal - Eigen::Vector3d(0, 0, -1)).norm(), 0.0, 1e-12);
  }
}

}  // namespace
}  // namespace cellplan::planning
