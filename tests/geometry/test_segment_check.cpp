// The segment check proves what it passes: the motion bound holds on the real robot, a thin plate
// between two samples is found, a free motion is proved free, contact is a tolerance on the
// scene's geometry, and on random motions through a cluttered cell nothing a dense sampling finds
// in collision is passed.

#include <gtest/gtest.h>

#include <random>

#include "geometry/kinematics.h"
#include "geometry/motion_bound.h"
#include "geometry/segment_check.h"
#include "test_support.h"

namespace cellplan::geometry {
namespace {

using test::hironx;

EnvironmentObject boxAt(const std::string& name, const Eigen::Vector3d& size, const Pose& pose) {
  return {name, {PlacedShape{Box{size}, pose}}};
}

Pose at(const Eigen::Vector3d& p) {
  Pose T = Pose::Identity();
  T.translation() = p;
  return T;
}

// The sampled check this replaces: a collision check every 0.01 rad of the largest joint change.
bool sampledFree(const CollisionWorld& world, CollisionData& data, const Eigen::VectorXd& a, const Eigen::VectorXd& b,
                 const std::vector<MovableObject>& objects = {}, double resolution = 0.01) {
  const int n = std::max(1, static_cast<int>(std::ceil((b - a).cwiseAbs().maxCoeff() / resolution)));
  for (int k = 0; k <= n; ++k)
    if (checkCollision(world, data, a + (b - a) * (double(k) / n), objects).collision) return false;
  return true;
}

// A motion of the chest and the right arm from the initial pose: every joint turns by `by`.
Eigen::VectorXd turned(const RobotModel& robot, double by) {
  Eigen::VectorXd q = robot.defaultConfiguration();
  for (int v : robot.groupNamed("torso").variables) q[v] += by;
  for (int v : robot.groupNamed("rarm").variables) q[v] += (v % 2 ? -by : by);
  return q.cwiseMax(robot.lowerLimits()).cwiseMin(robot.upperLimits());
}

TEST(MotionBound, NoPointOfTheRobotOutrunsIt) {
  const RobotModel& robot = *hironx();
  const MotionBound bound(robot);
  std::mt19937_64 rng(7);
  KinematicsData data(robot);
  for (int trial = 0; trial < 40; ++trial) {
    const Eigen::VectorXd a = robot.randomConfiguration(rng), b = robot.randomConfiguration(rng);
    for (std::size_t l = 0; l < robot.links().size(); ++l) {
      const LinkId link(static_cast<std::uint32_t>(l));
      for (const auto& shape : robot.link(link).collision) {
        const TriangleMesh surface = triangulated(shape.geometry, 8);
        const double bound_m = bound.weights(link, reachFromOrigin(shape)).dot((b - a).cwiseAbs());
        // Each vertex's path, measured at 400 points along the segment.
        std::vector<Eigen::Vector3d> last;
        std::vector<double> length(surface.vertices.size(), 0.0);
        for (int k = 0; k <= 400; ++k) {
          forwardKinematics(robot, a + (b - a) * (k / 400.0), data);
          for (std::size_t v = 0; v < surface.vertices.size(); ++v) {
            const Eigen::Vector3d p = data.linkPose(link) * shape.pose * surface.vertices[v];
            if (k > 0) length[v] += (p - last[v]).norm();
            if (last.size() <= v) last.push_back(p);
            last[v] = p;
          }
        }
        for (double travelled : length) ASSERT_LE(travelled, bound_m + 1e-9) << robot.link(link).name;
      }
    }
  }
}

TEST(MotionBound, CommonJointsMoveNoPairApart) {
  const RobotModel& robot = *hironx();
  const MotionBound bound(robot);
  // Only the chest turns: the right hand's fingers and the right wrist keep their distance.
  Eigen::VectorXd dq = Eigen::VectorXd::Zero(robot.variableCount());
  dq[robot.groupNamed("torso").variables.front()] = 1.0;
  const LinkId finger = robot.linkNamed("RHAND_FINGER0_Link"), wrist = robot.linkNamed("RARM_JOINT5_Link");
  EXPECT_EQ(bound.relativeTravel(finger, 0.05, wrist, 0.05, dq), 0.0);
  EXPECT_GT(bound.travel(finger, 0.05, dq), 0.3);  // in the world the fingertip swings far
}

// True when a sampling at 0.1 mm of the fastest point finds a collision on the segment.
bool denseCollides(const CollisionWorld& world, CollisionData& data, const Eigen::VectorXd& a, const Eigen::VectorXd& b,
                   const std::vector<MovableObject>& objects = {}) {
  const int n = std::max(1, static_cast<int>(std::ceil(world.motionBound().fastestPoint(a, b) / 1e-4)));
  for (int k = 0; k <= n; ++k)
    if (checkCollision(world, data, a + (b - a) * (double(k) / n), objects).collision) return true;
  return false;
}

class ThinPlate : public ::testing::Test {
 protected:
  // Where the fastest corner of the right finger's box is at fraction f of the way a -> b: a
  // plate of 2 x 30 x 30 mm across its way there, reaching 1 mm past the corner over the finger.
  static Pose plateOnTheWay(const RobotModel& robot, const Eigen::VectorXd& a, const Eigen::VectorXd& b, double f) {
    const LinkId finger = robot.linkNamed("RHAND_FINGER0_Link");
    const PlacedShape& box = robot.link(finger).collision.front();
    const Eigen::Vector3d half = 0.5 * std::get<Box>(box.geometry).size;
    const auto shape = [&](double g) { return linkPose(robot, finger, a + g * (b - a)) * box.pose; };
    const Pose here = shape(f), next = shape(f + 1e-4);
    Eigen::Vector3d corner = Eigen::Vector3d::Zero(), v = Eigen::Vector3d::UnitX();
    double fastest = -1.0;
    for (int i = 0; i < 8; ++i) {
      const Eigen::Vector3d c(i & 1 ? half.x() : -half.x(), i & 2 ? half.y() : -half.y(), i & 4 ? half.z() : -half.z());
      const Eigen::Vector3d d = next * c - here * c;
      if (d.norm() > fastest) fastest = d.norm(), corner = here * c, v = d.normalized();
    }
    Eigen::Vector3d out = corner - here.translation();
    out = (out - out.dot(v) * v).normalized();
    Pose T = Pose::Identity();
    T.linear().col(0) = v;
    T.linear().col(1) = out;
    T.linear().col(2) = v.cross(out);
    T.translation() = corner + (0.015 - 0.001) * out;
    return T;
  }
  static CollisionWorld cellWithPlate(const Pose& T) {
    return CollisionWorld(hironx(), {boxAt("thin_plate", {0.002, 0.03, 0.03}, T)});
  }
};

// The finding: a sweep of the chest and the arm, every joint turning alike, whose fingertip moves
// further between two of the sampled check's steps (0.01 rad of the largest joint) than the plate
// is thick. Such sweeps are looked for from random poses of the arm held out, the plate put across
// the fingertip's way between two steps, until the sampled check passes three that a dense
// sampling shows colliding: each is refused by the proof.
TEST_F(ThinPlate, BetweenTwoSamplesIsFound) {
  const auto robot = hironx();
  const CollisionWorld alone(robot, {});
  CollisionData self(alone);
  std::mt19937_64 rng(5);
  int found = 0;
  for (int pose = 0; pose < 2000 && found < 3; ++pose) {
    const Eigen::VectorXd base = robot->randomConfiguration(rng);
    // The arm held out, its fingers well away from the body: a far reach, and nothing else near.
    const Eigen::Vector3d reach = linkPose(*robot, robot->linkNamed("RHAND_FINGER0_Link"), base).translation();
    if (reach.head<2>().norm() < 0.4 || reach.z() < -0.1 || checkCollision(alone, self, base).collision) continue;
    for (int signs = 0; signs < 128 && found < 3; ++signs) {
      Eigen::VectorXd a = base, b = base;
      int bit = 0;
      for (const char* group : {"torso", "rarm"}) {
        for (int v : robot->groupNamed(group).variables) {
          const double by = (signs >> bit++) & 1 ? 0.2 : -0.2;
          a[v] -= by, b[v] += by;
        }
      }
      if (!robot->withinLimits(a) || !robot->withinLimits(b) || !sampledFree(alone, self, a, b)) continue;
      const int n = static_cast<int>(std::ceil((b - a).cwiseAbs().maxCoeff() / 0.01));
      for (int k = 0; k < n && found < 3; ++k) {
        const CollisionWorld world = cellWithPlate(plateOnTheWay(*robot, a, b, (k + 0.5) / n));
        CollisionData data(world);
        if (!sampledFree(world, data, a, b) || !denseCollides(world, data, a, b)) continue;
        ++found;
        const SegmentCheck r = checkSegment(world, data, a, b);
        EXPECT_FALSE(r.free) << "pose " << pose << ", signs " << signs << ", step " << k << " of " << n;
        EXPECT_NE((r.pair.body_a + r.pair.body_b).find("thin_plate"), std::string::npos);
        EXPECT_TRUE(checkCollision(world, data, a + r.at * (b - a)).collision);
      }
    }
  }
  ASSERT_EQ(found, 3) << "no sweep that the sampled check steps over: the test's premise is gone";
}

TEST_F(ThinPlate, AFreeMotionIsProvedFree) {
  const auto robot = hironx();
  const Eigen::VectorXd a = turned(*robot, -0.25), b = turned(*robot, 0.25);
  // The plate moved 25 cm up and away: nothing on the way.
  Pose T = plateOnTheWay(*robot, a, b, 0.5);
  T.translation() += Eigen::Vector3d(0.25, 0.0, 0.25);
  const CollisionWorld world = cellWithPlate(T);
  CollisionData data(world);
  const SegmentCheck r = checkSegment(world, data, a, b);
  EXPECT_TRUE(r.free) << r.pair.body_a << " / " << r.pair.body_b;
  EXPECT_EQ(r.unproved, 0);
  EXPECT_GT(r.fastest, 0.1);  // the fingertip moves tens of centimetres
}

// A box held in the right hand, 2 cm below its TCP.
MovableObject heldBox(const RobotModel& robot, const Eigen::Vector3d& size) {
  const Arm& arm = robot.armNamed("right");
  MovableObject m{"box",
                  CollisionGeometry({PlacedShape{Box{size}, Pose::Identity()}}),
                  arm.tcp,
                  at({0, 0, 0.02}),
                  {},
                  true,
                  kContactTolerance};
  for (std::size_t l = 0; l < robot.links().size(); ++l) {
    const std::string& name = robot.links()[l].name;
    if (name.rfind("RHAND", 0) == 0 || name.rfind("RARM_JOINT5", 0) == 0)
      m.touching_links.push_back(LinkId(static_cast<std::uint32_t>(l)));
  }
  return m;
}

class Contact : public ::testing::Test {
 protected:
  Contact() : robot_(hironx()), q_(robot_->defaultConfiguration()) {}
  std::shared_ptr<const RobotModel> robot_;
  Eigen::VectorXd q_;
};

TEST_F(Contact, AnObjectMayRestWithinTheToleranceButNotDeeper) {
  // Resting upright, its bottom at z = -0.2.
  MovableObject box = heldBox(*robot_, {0.05, 0.05, 0.10});
  box.attached_to.reset();
  box.pose = at({0.35, -0.2, -0.15});
  const auto worldAt = [&](double below) {
    return CollisionWorld(robot_, {boxAt("table", {0.3, 0.3, 0.04}, at({0.35, -0.2, -0.2 - below - 0.02}))});
  };
  for (const auto& [below, free] : std::vector<std::pair<double, bool>>{
           {0.0, true}, {-0.0005, true}, {-0.0015, false}, {-0.0175, false}, {0.002, true}}) {
    const CollisionWorld world = worldAt(below);
    CollisionData data(world);
    EXPECT_EQ(!checkCollision(world, data, q_, {box}).collision, free) << "table top " << below * 1e3 << " mm below";
    EXPECT_EQ(checkSegment(world, data, q_, q_, {box}).free, free) << "table top " << below * 1e3 << " mm below";
  }
  // Without the contact tolerance, resting on it exactly is touching it.
  box.support_contact = 0.0;
  const CollisionWorld world = worldAt(-0.0005);
  CollisionData data(world);
  EXPECT_TRUE(checkCollision(world, data, q_, {box}).collision);
}

TEST_F(Contact, ASidewaysGrazeIsACollision) {
  MovableObject box = heldBox(*robot_, {0.05, 0.05, 0.10});
  box.attached_to.reset();
  box.pose = at({0.35, -0.2, -0.15});
  // A wall whose face is 0.5 mm inside the box's side: lifting does not clear it.
  const CollisionWorld world(robot_,
                             {boxAt("wall", {0.02, 0.3, 0.3}, at({0.35 + 0.025 + 0.01 - 0.0005, -0.2, -0.15}))});
  CollisionData data(world);
  EXPECT_TRUE(checkCollision(world, data, q_, {box}).collision);
}

// Random motions of the right arm and chest through a cell of small boxes, the arm holding a box:
// every motion that a sampling at 0.5 mm of the fastest point finds in collision is refused by
// the proof, and every collision the proof reports is there.
TEST(SegmentCheck, PassesNothingADenseSamplingRefuses) {
  const auto robot = hironx();
  std::mt19937_64 rng(test::fuzzSeed(11));
  std::uniform_real_distribution<double> x(0.2, 0.6), y(-0.5, 0.1), z(-0.15, 0.25), s(0.003, 0.04);
  std::vector<EnvironmentObject> cell;
  for (int k = 0; k < 25; ++k) {
    Pose T = at({x(rng), y(rng), z(rng)});
    T.linear() = Eigen::Quaterniond::UnitRandom().toRotationMatrix();
    cell.push_back(boxAt("box" + std::to_string(k), {s(rng), s(rng), s(rng)}, T));
  }
  const CollisionWorld world(robot, cell);
  CollisionData data(world);
  const std::vector<MovableObject> held{heldBox(*robot, {0.04, 0.04, 0.06})};
  const Eigen::VectorXd home = robot->defaultConfiguration();
  std::normal_distribution<double> step(0.0, 0.25);
  int refused = 0, passed = 0;
  for (int trial = 0; trial < 600; ++trial) {
    Eigen::VectorXd a = home, b = home;
    for (const char* group : {"torso", "rarm"}) {
      for (int v : robot->groupNamed(group).variables) a[v] += step(rng), b[v] += step(rng);
    }
    a = a.cwiseMax(robot->lowerLimits()).cwiseMin(robot->upperLimits());
    b = b.cwiseMax(robot->lowerLimits()).cwiseMin(robot->upperLimits());
    if (checkCollision(world, data, a, held).collision || checkCollision(world, data, b, held).collision) continue;
    const SegmentCheck proof = checkSegment(world, data, a, b, held);
    const int n = std::max(1, static_cast<int>(std::ceil(proof.fastest / 5e-4)));
    bool dense_free = true;
    for (int k = 1; k < n && dense_free; ++k)
      dense_free = !checkCollision(world, data, a + (b - a) * (double(k) / n), held).collision;
    if (!dense_free) {
      EXPECT_FALSE(proof.free) << "trial " << trial << ": a collision the proof passed";
    }
    if (!proof.free) {
      EXPECT_TRUE(checkCollision(world, data, a + proof.at * (b - a), held).collision);
    }
    (proof.free ? passed : refused)++;
  }
  // The cell is cluttered enough that both outcomes occur.
  EXPECT_GT(refused, 10);
  EXPECT_GT(passed, 10);
  std::cout << "[ figures  ] " << passed << " motions proved free, " << refused << " refused\n";
}

}  // namespace
}  // namespace cellplan::geometry
