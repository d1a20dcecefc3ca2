// Self-collision, the cell, a held object, distances, and the broad phase cross-checked.

#include <gtest/gtest.h>

#include <random>

#include "geometry/arm_ik.h"
#include "geometry/collision_world.h"
#include "geometry/self_collision.h"
#include "planning/reachability.h"
#include "test_meshes.h"
#include "test_support.h"

namespace cellplan::geometry {
namespace {

using test::hironx;

bool involves(const CollisionResult& r, const std::string& a, const std::string& b) {
  for (const auto& p : r.pairs) {
    const bool match_a = p.body_a.find(a) != std::string::npos || p.body_b.find(a) != std::string::npos;
    const bool match_b = p.body_a.find(b) != std::string::npos || p.body_b.find(b) != std::string::npos;
    if (match_a && match_b) return true;
  }
  return false;
}

CollisionRequest allPairs() {
  CollisionRequest r;
  r.all_pairs = true;
  return r;
}

using planning::topDownGrasp;

class Cell : public ::testing::Test {
 protected:
  // A table 15 cm below WAIST: the hand reaches its top with a top-down grasp at x = 0.28 m.
  static planning::TableTop testTable() {
    planning::TableTop t;
    t.height = -0.15;
    t.x_range = {0.2, 0.75};  // 11 cm in front of the waist
    return t;
  }
  Cell() : table_(testTable()), world_(hironx(), {planning::tableObject(table_)}), data_(world_) {}
  const RobotModel& robot() const { return world_.robot(); }
  Eigen::VectorXd armAt(const std::string& arm, const Pose& T, Eigen::VectorXd seed) const {
    const ArmIkSolver solver(robot(), arm);
    const IkResult r = solver.solve(T, {seed});
    EXPECT_TRUE(r.solved()) << arm << ": " << r.reason;
    return r.solved() ? r.solutions.front() : seed;
  }
  planning::TableTop table_;
  CollisionWorld world_;
  CollisionData data_;
};

TEST_F(Cell, NamedPosesAreFreeOfSelfCollisionAndOfTheTable) {
  for (const auto& name : robot().namedPoseNames()) {
    const CollisionResult r = checkCollision(world_, data_, robot().namedPose(name), {}, allPairs());
    EXPECT_FALSE(r.collision) << name << ": "
                              << (r.pairs.empty() ? "" : r.pairs[0].body_a + " <-> " + r.pairs[0].body_b);
  }
}

TEST_F(Cell, ArmFoldedIntoTheChestIsInSelfCollision) {
  Eigen::VectorXd q = robot().namedPose("initial");
  const JointGroup& rarm = robot().groupNamed("rarm");
  // Shoulder turned inwards, arm raised, elbow fully bent: the upper arm presses into the chest.
  q[rarm.variables[0]] = 1.0;
  q[rarm.variables[1]] = -1.0;
  q[rarm.variables[2]] = -2.7;
  const CollisionResult r = checkCollision(world_, data_, q, {}, allPairs());
  EXPECT_TRUE(r.collision);
  EXPECT_TRUE(involves(r, "CHEST", "RARM")) << r.pairs.size();
}

TEST_F(Cell, BothHandsAtOnePointCollideWithEachOther) {
  Eigen::VectorXd q = robot().namedPose("initial");
  const Eigen::Vector3d p(0.35, 0.0, -0.05);
  q = armAt("right", topDownGrasp(p, 0.0), q);
  q = armAt("left", topDownGrasp(p, M_PI / 2), q);
  const CollisionResult r = checkCollision(world_, data_, q, {}, allPairs());
  EXPECT_TRUE(r.collision);
  EXPECT_TRUE(involves(r, "RHAND", "LHAND") || involves(r, "RARM_JOINT5", "LARM_JOINT5") ||
              involves(r, "RHAND", "LARM") || involves(r, "LHAND", "RARM"));
  // 15 cm apart, the same hands are clear of each other.
  Eigen::VectorXd apart = robot().namedPose("initial");
  apart = armAt("right", topDownGrasp(p - Eigen::Vector3d(0, 0.075, 0), 0.0), apart);
  apart = armAt("left", topDownGrasp(p + Eigen::Vector3d(0, 0.075, 0), M_PI / 2), apart);
  EXPECT_FALSE(checkCollision(world_, data_, apart).collision);
}

TEST_F(Cell, FingertipsPushedIntoTheTableCollideWithIt) {
  const planning::TableTop& table = table_;
  Eigen::VectorXd q = robot().namedPose("initial");
  // The TCP sits between the finger pads, 15 mm short of the fingertips.
  q = armAt("right", topDownGrasp(Eigen::Vector3d(0.28, -0.2, table.height + 0.005), 0.0), q);
  const CollisionResult r = checkCollision(world_, data_, q, {}, allPairs());
  EXPECT_TRUE(involves(r, "table", "RHAND_FINGER"));
  q = armAt("right", topDownGrasp(Eigen::Vector3d(0.28, -0.2, table.height + 0.03), 0.0), q);
  EXPECT_FALSE(checkCollision(world_, data_, q).collision);
}

TEST_F(Cell, HeldObjectIsCheckedAgainstTheCellButNotAgainstTheFingersHoldingIt) {
  const Arm& arm = robot().armNamed("right");
  const planning::TableTop& table = table_;
  Eigen::VectorXd q = robot().namedPose("initial");
  q = armAt("right", topDownGrasp(Eigen::Vector3d(0.28, -0.2, table.height + 0.12), 0.0), q);
  q[robot().groupNamed("rhand").variables[0]] = 0.02;  // closed on a 50 mm box: the finger pads press into it
  // A 5 x 5 x 10 cm box held between the fingers, its long axis along the approach.
  Pose T_tcp_box = Pose::Identity();
  T_tcp_box.translation() = Eigen::Vector3d(0, 0, 0.03);
  MovableObject box{"box",
                    CollisionGeometry({{Box{Eigen::Vector3d(0.05, 0.05, 0.1)}, Pose::Identity()}}),
                    arm.tcp,
                    T_tcp_box,
                    {robot().linkNamed("RHAND_FINGER0_Link"), robot().linkNamed("RHAND_FINGER1_Link"),
                     robot().linkNamed("RARM_JOINT5_Link")}};
  EXPECT_FALSE(checkCollision(world_, data_, q, {box}).collision);
  // Lowered 5 cm: the box's bottom (8 cm below the TCP) goes into the table; the hand does not.
  const Eigen::VectorXd low = armAt("right", topDownGrasp(Eigen::Vector3d(0.28, -0.2, table.height + 0.07), 0.0), q);
  EXPECT_FALSE(checkCollision(world_, data_, low).collision);
  const CollisionResult r = checkCollision(world_, data_, low, {box}, allPairs());
  EXPECT_TRUE(involves(r, "box", "table"));
  // Without the fingers allowed to touch it, the grasp itself is a collision.
  box.touching_links.clear();
  EXPECT_TRUE(involves(checkCollision(world_, data_, q, {box}, allPairs()), "box", "RHAND_FINGER"));
}

TEST_F(Cell, ObjectRestingOnTheTableIsAnObstacleForTheArm) {
  const planning::TableTop& table = table_;
  Pose T_world_box = Pose::Identity();
  T_world_box.translation() = Eigen::Vector3d(0.28, -0.2, table.height + 0.05);
  const MovableObject box{"box",        CollisionGeometry({{Box{Eigen::Vector3d(0.05, 0.05, 0.1)}, Pose::Identity()}}),
                          std::nullopt, T_world_box,
                          {},           false};
  Eigen::VectorXd q = robot().namedPose("initial");
  q = armAt("right", topDownGrasp(Eigen::Vector3d(0.28, -0.2, table.height + 0.09), 0.0), q);  // closed hand on it
  EXPECT_TRUE(involves(checkCollision(world_, data_, q, {box}, allPairs()), "box", "RHAND"));
}

TEST_F(Cell, DistanceShrinksAsTheHandNearsTheTableAndIsZeroInContact) {
  const planning::TableTop& table = table_;
  Eigen::VectorXd q = robot().namedPose("initial");
  double previous = std::numeric_limits<double>::infinity();
  for (double h : {0.10, 0.06, 0.03}) {  // the hand, not the waist, is then closest to the table
    q = armAt("right", topDownGrasp(Eigen::Vector3d(0.28, -0.2, table.height + h), 0.0), q);
    CollisionRequest env_only;
    env_only.self = false;
    const DistanceResult d = distance(world_, data_, q, {}, env_only);
    EXPECT_LT(d.distance, previous);
    // Fingertips are 15 mm beyond the TCP: the gap is the height less that.
    EXPECT_NEAR(d.distance, h - 0.015, 0.01) << d.body_a << " <-> " << d.body_b;
    previous = d.distance;
  }
  q = armAt("right", topDownGrasp(Eigen::Vector3d(0.28, -0.2, table.height), 0.0), q);
  EXPECT_LE(distance(world_, data_, q).distance, 0.0);
}

TEST(CollisionWorld, BroadPhaseAgreesWithPairwiseDistancesInAClutteredCell) {
  // Many boxes around the robot: the environment tree's answer against the direct pairwise one.
  std::vector<EnvironmentObject> cell;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> x(0.1, 0.7), y(-0.6, 0.6), z(-0.25, 0.5), s(0.02, 0.12);
  for (int i = 0; i < 15; ++i) {
    Pose T = Pose::Identity();
    T.translation() = Eigen::Vector3d(x(rng), y(rng), z(rng));
    cell.push_back({"box" + std::to_string(i), {{Box{Eigen::Vector3d(s(rng), s(rng), s(rng))}, T}}});
  }
  const CollisionWorld world(hironx(), cell);
  CollisionData data(world);
  int collisions = 0;
  for (int i = 0; i < 300; ++i) {
    const Eigen::VectorXd q = world.robot().randomConfiguration(rng);
    const bool hit = checkCollision(world, data, q).collision;
    const double d = distance(world, data, q).distance;
    EXPECT_EQ(hit, d <= 0.0) << "configuration " << i << ", distance " << d;
    collisions += hit;
  }
  EXPECT_GT(collisions, 30);  // the check is not vacuous either way
  EXPECT_LT(collisions, 290);
}

TEST(CollisionWorld, ConvexPolyhedronAndMeshObstaclesAnswerAsTheBoxTheyDescribe) {
  // The same obstacle as a box primitive, a convex polyhedron and a general mesh: three FCL code
  // paths that must agree on every configuration.
  const Eigen::Vector3d size(0.4, 0.4, 0.008);  // a plate thinner than any link
  Pose T = Pose::Identity();
  T.translation() = Eigen::Vector3d(0.35, -0.15, 0.0);
  const auto mesh = std::make_shared<TriangleMesh>(test::boxMesh(size));
  const CollisionWorld as_box(hironx(), {{"obstacle", {{Box{size}, T}}}});
  const CollisionWorld as_convex(hironx(), {{"obstacle", {{Mesh{mesh, true}, T}}}});
  const CollisionWorld as_mesh(hironx(), {{"obstacle", {{Mesh{mesh, false}, T}}}});
  CollisionData box_data(as_box), convex_data(as_convex), mesh_data(as_mesh);
  CollisionRequest environment_only;
  environment_only.self = false;
  std::mt19937_64 rng(9);
  int hits = 0;
  for (int i = 0; i < 300; ++i) {
    const Eigen::VectorXd q = as_box.robot().randomConfiguration(rng);
    const bool box_hit = checkCollision(as_box, box_data, q, {}, environment_only).collision;
    EXPECT_EQ(box_hit, checkCollision(as_convex, convex_data, q, {}, environment_only).collision) << i;
    // A mesh is a surface: a link wholly inside it would not touch it. None fits inside the plate.
    EXPECT_EQ(box_hit, checkCollision(as_mesh, mesh_data, q, {}, environment_only).collision) << i;
    hits += box_hit;
  }
  EXPECT_GT(hits, 20);
}

TEST(CollisionWorld, StoredSelfCollisionMatrixIsWhatSamplingGivesAgain) {
  const RobotModel& robot = *hironx();
  const SelfCollisionMatrix stored =
      readSelfCollisionMatrix(test::hironxDescription().parent_path() / "hironx.self_collision.json");
  SelfCollisionSampling sampling;
  sampling.samples = stored.samples;
  sampling.seed = stored.seed;
  const SelfCollisionMatrix again = computeSelfCollisionMatrix(robot, sampling);
  ASSERT_EQ(again.allowed.size(), stored.allowed.size());
  for (std::size_t i = 0; i < again.allowed.size(); ++i) {
    EXPECT_EQ(again.allowed[i].link_a, stored.allowed[i].link_a);
    EXPECT_EQ(again.allowed[i].link_b, stored.allowed[i].link_b);
    EXPECT_EQ(again.allowed[i].reason, stored.allowed[i].reason);
  }
  // Links joined by a joint are never checked; the two hands always are.
  EXPECT_TRUE(robot.isSelfCollisionAllowed(robot.linkNamed("RARM_JOINT4_Link"), robot.linkNamed("RARM_JOINT5_Link")));
  EXPECT_FALSE(robot.isSelfCollisionAllowed(robot.linkNamed("RARM_JOINT5_Link"), robot.linkNamed("LARM_JOINT5_Link")));
}

}  // namespace
}  // namespace cellplan::geometry
