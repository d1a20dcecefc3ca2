#include <gtest/gtest.h>

#include "planning/reachability.h"
#include "test_support.h"

namespace cellplan::planning {
namespace {

class Reachability : public ::testing::Test {
 protected:
  static ReachabilityMap compute(const TableTop& table) {
    const geometry::CollisionWorld world(test::hironx(), {tableObject(table)});
    return computeReachability(world, table, test::hironx()->namedPose("initial"));
  }
};

TEST_F(Reachability, ArmsReachMirrorImagesOfEachOther) {
  // HiroNX is symmetric about its x-z plane, and the table is centred: the left arm's map is the
  // right arm's mirrored in y. (A cross-check of both IK chains, the collision model and the grid.)
  TableTop table;
  table.height = -0.12;
  const ReachabilityMap map = compute(table);
  ASSERT_EQ(map.arms, (std::vector<std::string>{"right", "left"}));
  const std::size_t ny = map.ys.size();
  int reachable = 0;
  for (std::size_t ix = 0; ix < map.xs.size(); ++ix) {
    for (std::size_t iy = 0; iy < ny; ++iy) {
      EXPECT_EQ(map.at(0, ix, iy), map.at(1, ix, ny - 1 - iy)) << "x " << map.xs[ix] << " y " << map.ys[iy];
      reachable += map.at(0, ix, iy);
    }
  }
  EXPECT_GT(reachable, 10);
}

TEST_F(Reachability, EachArmReachesItsOwnSideNearTheBodyAndNotTheFarEdge) {
  TableTop table;
  table.height = -0.12;
  const ReachabilityMap map = compute(table);
  auto cell = [&](double x, double y) {
    std::size_t ix = 0, iy = 0;
    for (std::size_t i = 0; i < map.xs.size(); ++i) ix = std::abs(map.xs[i] - x) < std::abs(map.xs[ix] - x) ? i : ix;
    for (std::size_t i = 0; i < map.ys.size(); ++i) iy = std::abs(map.ys[i] - y) < std::abs(map.ys[iy] - y) ? i : iy;
    return std::make_pair(ix, iy);
  };
  // In front of the right shoulder, 30 cm out: the right arm yes.
  const auto [rx, ry] = cell(0.3, -0.2);
  EXPECT_TRUE(map.at(0, rx, ry));
  // 70 cm out is beyond the arm's 0.5 m reach from the shoulder.
  const auto [fx, fy] = cell(0.7, -0.2);
  EXPECT_FALSE(map.at(0, fx, fy));
  EXPECT_FALSE(map.at(1, fx, fy));
  EXPECT_LT(map.fraction(0), 0.5);
}

TEST_F(Reachability, ALowerTableLeavesLessWithinReach) {
  TableTop high, low;
  high.height = -0.10;
  low.height = -0.22;
  EXPECT_GT(compute(high).fraction(0), compute(low).fraction(0));
}

}  // namespace
}  // namespace cellplan::planning
