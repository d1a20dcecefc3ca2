// hironx-sim's object (execution/src/simulator_object.h), step by step: the right hand closed on
// the box, its arm still, takes hold, and the box moves with it; opening lets go; a hand that
// closes as its arm moves off (a transit after a release) holds nothing.
#include <gtest/gtest.h>

#include "geometry/kinematics.h"
#include "simulator_object.h"
#include "test_plans.h"
#include "test_support.h"

namespace cellplan::execution::sim {
namespace {

class HeldBox : public ::testing::Test {
 protected:
  void SetUp() override {
    robot_ = test::hironx();
    const geometry::Arm& right = robot_->arms().front();
    finger_ = robot_->groups()[*right.hand].variables.front();
    joint_ = robot_->groups()[right.group].variables.front();
    q_ = robot_->defaultConfiguration();
    q_[finger_] = 0.035;
    // The box where the right hand's TCP is: between its fingers.
    box_.mesh = test::datasetsDir() / "objects/box_5x5x10.obj";
    box_.initial = geometry::linkPose(*robot_, right.tcp, q_);
  }
  std::vector<std::string> follow(HeldObject& o) {
    const HeldObject::Followed f = o.follow(q_);
    EXPECT_FALSE(f.strained);
    return f.changes;
  }

  std::shared_ptr<const geometry::RobotModel> robot_;
  int finger_ = 0, joint_ = 0;
  Eigen::VectorXd q_;
  planning::Plan::Object box_;
};

TEST_F(HeldBox, ClosingAStillHandOnItTakesHoldAndOpeningLetsGo) {
  HeldObject box(*robot_, box_, q_);
  q_[finger_] = 0.030;
  EXPECT_TRUE(follow(box).empty());  // closing
  q_[finger_] = 0.025;
  EXPECT_TRUE(follow(box).empty());
  EXPECT_EQ(follow(box), std::vector<std::string>{"the right hand takes hold of box_5x5x10"});  // closed
  q_[joint_] += 0.2;  // carried: the box moves with the hand
  EXPECT_TRUE(follow(box).empty());
  const geometry::Pose tcp = geometry::linkPose(*robot_, robot_->arms().front().tcp, q_);
  EXPECT_LT((box.pose().translation() - tcp.translation()).norm(), 1e-9);
  q_[finger_] = 0.035;
  EXPECT_EQ(follow(box), std::vector<std::string>{"the right hand lets go of box_5x5x10"});
  q_[joint_] -= 0.2;  // the box stays where it was let go
  EXPECT_TRUE(follow(box).empty());
  EXPECT_LT((box.pose().translation() - tcp.translation()).norm(), 1e-9);
}

// A table `below` under the box's bottom where it starts (its centre 5 cm above the bottom).
geometry::SupportSurface surfaceUnder(const geometry::Pose& box, double below) {
  return test::tableSurface(box.translation().z() - 0.05 - below);
}

// Let go where a support surface holds it up, the box rests; let go 30 mm above one, it falls:
// the drop is said, with where.
TEST_F(HeldBox, LettingGoWhereNothingHoldsItUpIsADrop) {
  box_.initial.linear().setIdentity();  // upright, standing on its 5 x 5 cm face
  for (const auto& [below, drops] : std::vector<std::pair<double, bool>>{{0.0, false}, {0.03, true}}) {
    q_[finger_] = 0.035;
    HeldObject box(*robot_, box_, q_, {surfaceUnder(box_.initial, below)});
    q_[finger_] = 0.025;
    follow(box);
    follow(box);  // closed: held
    q_[finger_] = 0.035;
    const HeldObject::Followed f = box.follow(q_);
    EXPECT_EQ(f.changes, std::vector<std::string>{"the right hand lets go of box_5x5x10"});
    EXPECT_EQ(f.dropped.has_value(), drops) << below;
    if (drops) {
      EXPECT_EQ(f.dropped.value_or(""), "box_5x5x10 is let go 30.0 mm above table: nothing holds it up: it falls");
    }
  }
}

// Let go 0.8 mm above the table (within the contact tolerance), the box settles onto it: its pose
// is then the resting one, 0.8 mm lower, not where the hand opened. That is the measured outcome.
TEST_F(HeldBox, LetGoJustAboveASurfaceItSettlesOntoItAndRestsThere) {
  box_.initial.linear().setIdentity();
  q_[finger_] = 0.035;
  HeldObject box(*robot_, box_, q_, {surfaceUnder(box_.initial, 0.0008)});
  EXPECT_TRUE(box.restingOn().empty());  // not yet observed let go of
  q_[finger_] = 0.025;
  follow(box);
  follow(box);
  EXPECT_EQ(box.heldBy(), std::vector<std::string>{"right"});
  const Eigen::Vector3d opened_at = box.pose().translation();
  q_[finger_] = 0.035;
  const HeldObject::Followed f = box.follow(q_);
  EXPECT_FALSE(f.dropped);
  EXPECT_TRUE(box.heldBy().empty());
  EXPECT_EQ(box.restingOn(), "table");
  EXPECT_NEAR(box.pose().translation().z(), opened_at.z() - 0.0008, 1e-9);
  EXPECT_NEAR((box.pose().translation() - opened_at).head<2>().norm(), 0.0, 1e-9);
}

TEST_F(HeldBox, AHandClosingAsItsArmMovesOffHoldsNothing) {
  HeldObject box(*robot_, box_, q_);
  // Each step a little closer and 0.5 mrad of the shoulder (about 0.2 mm at the TCP, within the
  // box all along): over 1 mm in all while the fingers close.
  for (int k = 1; k <= 8; ++k) {
    q_[joint_] += 0.0005;
    q_[finger_] = 0.035 - 0.001 * k;
    EXPECT_TRUE(follow(box).empty());
  }
  EXPECT_TRUE(follow(box).empty()) << "closed as the arm moved: no grasp";
  q_[finger_] = 0.035, follow(box);
  q_[finger_] = 0.030, follow(box);  // the same closing where the arm now is, still: a grasp
  EXPECT_EQ(follow(box), std::vector<std::string>{"the right hand takes hold of box_5x5x10"});
}

}  // namespace
}  // namespace cellplan::execution::sim
