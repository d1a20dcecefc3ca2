// perception's bag reader (dataset_reader.h): a bag written from each rendered recording against
// its TUM folder, and bags with the faults a real one may have, each refused with its reason.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <random>

#include "bag_fixtures.h"
#include "geometry/errors.h"
#include "geometry/file_io.h"
#include "perception/dataset_reader.h"
#include "perception/perceive.h"
#include "recorder/recording_bag.h"
#include "test_support.h"

namespace cellplan {
namespace {

namespace fs = std::filesystem;
using test::FixtureBag;

const std::vector<std::string> kJoints{"J0", "J1"};

class BagTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("cellplan_bag_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path file(const std::string& name) const { return dir_ / name; }

  // A camera 1 m above WAIST looking down: WAIST -> camera_link (/tf, at each stamp in `posed`),
  // camera_link -> optical (/tf_static); images on /camera/depth/image_raw at stamps 1, 2, 3, 4.
  fs::path goodBag(const std::string& encoding = "16UC1", std::vector<double> posed = {1, 2, 3, 4},
                   const std::string& compression = "none") const {
    const fs::path f = file("good_" + compression + ".bag");
    FixtureBag bag(f, compression);
    Eigen::Isometry3d optical = Eigen::Isometry3d::Identity();
    bag.transform("camera_link", "camera_depth_optical_frame", 1.0, optical, true);
    for (double t : posed)
      bag.transform("WAIST", "camera_link", t, Eigen::Translation3d(0.1 * t, 0, 1.0) * Eigen::Isometry3d::Identity(),
                    false);
    for (double t : {1.0, 2.0, 3.0, 4.0}) {
      bag.cameraInfo("/camera/depth/camera_info", t);
      bag.image("/camera/depth/image_raw", encoding, t, "camera_depth_optical_frame", 1.234);
      bag.jointState(t, kJoints, {0.1 * t, -0.1 * t});
    }
    bag.close();
    return f;
  }

  fs::path dir_;
};

std::string refusal(const fs::path& bag, const perception::DatasetOptions& options = {}) {
  try {
    perception::openDataset(bag, options);
  } catch (const geometry::InputError& e) {
    return e.what();
  }
  return "(opened)";
}

TEST_F(BagTest, ReadsDepthPosesAndJointStatesOfAGoodBag) {
  const perception::Dataset d = perception::openDataset(goodBag());
  EXPECT_EQ(d.layout, perception::DatasetLayout::Bag);
  ASSERT_EQ(d.frames.size(), 4u);
  EXPECT_EQ(d.frames_skipped, 0u);
  ASSERT_TRUE(d.posed());
  // Frame 3's camera is at (0.3, 0, 1) in WAIST (tf at its stamp).
  EXPECT_NEAR((d.frames[2].camera_pose->translation() - Eigen::Vector3d(0.3, 0, 1)).norm(), 0.0, 1e-9);
  ASSERT_TRUE(d.joint_states);
  EXPECT_EQ(d.joint_states->names, kJoints);
  EXPECT_NEAR(d.joint_states->samples.at(d.frames[2].joint_state.value()).positions[0], 0.3, 1e-12);
  EXPECT_EQ(d.camera->intrinsics.width, 64);
  EXPECT_EQ(d.camera->intrinsics.fx, 50.0);
  const perception::PointCloud cloud = perception::readFrame(d, 1);
  ASSERT_EQ(cloud.validCount(), 64u * 48u);
  EXPECT_NEAR(cloud.points[0].z(), 1.234, 1e-6);  // 1234 mm
}

TEST_F(BagTest, ReadsBz2AndLz4ChunksAsTheUncompressedBag) {
  const perception::Dataset plain = perception::openDataset(goodBag());
  for (const std::string compression : {"bz2", "lz4"}) {
    const fs::path f = goodBag("16UC1", {1, 2, 3, 4}, compression);
    const perception::Dataset d = perception::openDataset(f);
    ASSERT_EQ(d.frames.size(), plain.frames.size()) << compression;
    EXPECT_TRUE(d.joint_states) << compression;
    EXPECT_EQ(perception::readFrame(d, 3).points, perception::readFrame(plain, 3).points) << compression;
    EXPECT_NE(fs::file_size(f), fs::file_size(file("good_none.bag"))) << compression << " chunks were not compressed";
  }
}

// The first entry of the first index record (rosbag writes its header fields in name order:
// conn, count, op=0x04, ver=1; then the data's length, then entries of time and offset).
std::size_t firstIndexOffsetAt(const std::string& bytes) {
  const std::string op("\x04\x00\x00\x00op=\x04", 8), ver("\x08\x00\x00\x00ver=\x01\x00\x00\x00", 12);
  const std::size_t at = bytes.find(op);
  if (at == std::string::npos || bytes.compare(at + op.size(), ver.size(), ver) != 0) return std::string::npos;
  return at + op.size() + ver.size() + 4 + 8;
}

TEST_F(BagTest, RefusesABagWhoseIndexPointsInsideAMessage) {
  const fs::path good = goodBag();
  std::string bytes = geometry::readTextFile(good);
  const std::size_t at = firstIndexOffsetAt(bytes);
  ASSERT_NE(at, std::string::npos) << "no index record found where rosbag writes one";
  std::uint32_t offset;
  std::memcpy(&offset, &bytes[at], 4);
  offset += 3;  // inside the message's record: rosbag_storage would read its length from there
  std::memcpy(&bytes[at], &offset, 4);
  const fs::path bad = file("bad_index.bag");
  std::ofstream(bad, std::ios::binary) << bytes;
  EXPECT_NE(refusal(bad).find("a truncated or corrupt ROS bag (at byte "), std::string::npos) << refusal(bad);
  EXPECT_NE(refusal(bad).find("an index entry at offset " + std::to_string(offset)), std::string::npos) << refusal(bad);
}

TEST_F(BagTest, RefusesAMessageWhoseArrayCountIsLargerThanItsBytes) {
  const fs::path good = goodBag();
  std::string bytes = geometry::readTextFile(good);
  // The first joint state's positions: a count of 2, then 0.1 (stamp 1: {0.1, -0.1}).
  const double first = 0.1;
  std::string pattern("\x02\x00\x00\x00", 4);
  pattern.append(reinterpret_cast<const char*>(&first), 8);
  const std::size_t at = bytes.find(pattern);
  ASSERT_NE(at, std::string::npos);
  const std::uint32_t huge = 0x40000000;  // 8 GB of doubles, as roscpp would allocate and clear
  std::memcpy(&bytes[at], &huge, 4);
  const fs::path bad = file("bad_count.bag");
  std::ofstream(bad, std::ios::binary) << bytes;
  EXPECT_NE(refusal(bad).find("/joint_states message 1: a corrupt sensor_msgs/JointState message (position: "
                              "1073741824 elements of 8 bytes"),
            std::string::npos)
      << refusal(bad);
}

TEST_F(BagTest, ReadsFloatMetresAsTheMillimetresOfTheSameWall) {
  const perception::Dataset d = perception::openDataset(goodBag("32FC1"));
  const perception::PointCloud cloud = perception::readFrame(d, 0);
  ASSERT_EQ(cloud.validCount(), 64u * 48u);
  EXPECT_NEAR(cloud.points[100].z(), 1.234, 1e-4);  // 0.2 mm steps (bag_module.cpp)
}

TEST_F(BagTest, SkipsAndCountsFramesWithoutAPose) {
  // tf covers stamps 1 to 2 only: images 3 and 4 lie past it.
  const perception::Dataset d = perception::openDataset(goodBag("16UC1", {1, 2}));
  EXPECT_EQ(d.frames.size(), 2u);
  EXPECT_EQ(d.frames_skipped, 2u);
  ASSERT_EQ(d.notes.size(), 1u);
  EXPECT_NE(d.notes[0].find("2 of 4 images on /camera/depth/image_raw skipped"), std::string::npos) << d.notes[0];
}

TEST_F(BagTest, RefusesABagWhoseImagesHaveNoPose) {
  const fs::path f = file("unposed.bag");
  FixtureBag bag(f);
  bag.transform("WAIST", "cam", 10.0, Eigen::Isometry3d::Identity(), false);
  bag.transform("WAIST", "cam", 11.0, Eigen::Isometry3d::Identity(), false);
  bag.cameraInfo("/camera/depth/camera_info", 1.0);
  bag.image("/camera/depth/image_raw", "16UC1", 1.0, "cam", 1.0);
  bag.close();
  EXPECT_NE(refusal(f).find("none of the 1 images on /camera/depth/image_raw has a camera pose in WAIST"),
            std::string::npos)
      << refusal(f);
}

TEST_F(BagTest, RefusesATruncatedBagAndRandomBytes) {
  const fs::path good = goodBag();
  const fs::path cut = file("cut.bag");
  fs::copy_file(good, cut);
  fs::resize_file(cut, fs::file_size(good) / 2);
  EXPECT_NE(refusal(cut).find("truncated"), std::string::npos) << refusal(cut);

  const fs::path noise = file("noise.bag");
  std::mt19937 rng(16);
  std::string bytes(100000, '\0');
  for (char& c : bytes) c = static_cast<char>(rng());
  std::ofstream(noise, std::ios::binary) << bytes;
  EXPECT_NE(refusal(noise).find("not a ROS bag (it does not begin with #ROSBAG V2.0)"), std::string::npos)
      << refusal(noise);
  // A bag's first line with noise after it.
  std::ofstream(noise, std::ios::binary) << "#ROSBAG V2.0\n" << bytes;
  EXPECT_NE(refusal(noise).find("a truncated or corrupt ROS bag"), std::string::npos) << refusal(noise);
}

TEST_F(BagTest, RefusesABagWithoutADepthTopic) {
  const fs::path f = file("no_depth.bag");
  FixtureBag bag(f);
  bag.cameraInfo("/camera/depth/camera_info", 1.0);
  bag.jointState(1.0, kJoints, {0, 0});
  bag.close();
  EXPECT_NE(
      refusal(f).find("no depth image topic (sensor_msgs/Image) in the bag; its topics: /camera/depth/camera_info"),
      std::string::npos)
      << refusal(f);
}

TEST_F(BagTest, RefusesAnUnknownEncodingByName) {
  const fs::path f = file("rgb.bag");
  FixtureBag bag(f);
  bag.cameraInfo("/camera/rgb/camera_info", 1.0);
  bag.image("/camera/rgb/image_raw", "rgb8", 1.0, "cam", 1.0);
  bag.close();
  EXPECT_NE(refusal(f).find("the image topics /camera/rgb/image_raw (rgb8) have no depth encoding"), std::string::npos)
      << refusal(f);
  perception::DatasetOptions chosen;
  chosen.depth_topic = "/camera/rgb/image_raw";
  EXPECT_NE(refusal(f, chosen).find("encoding 'rgb8' is not a depth encoding"), std::string::npos)
      << refusal(f, chosen);
}

TEST_F(BagTest, ListsSeveralDepthTopicsAndTakesTheOneChosen) {
  const fs::path f = file("two.bag");
  FixtureBag bag(f);
  bag.transform("WAIST", "cam", 1.0, Eigen::Isometry3d::Identity(), true);
  bag.cameraInfo("/a/camera_info", 1.0);
  bag.cameraInfo("/b/camera_info", 1.0);
  bag.image("/a/depth", "16UC1", 1.0, "cam", 1.0);
  bag.image("/b/depth", "32FC1", 1.0, "cam", 2.0);
  bag.close();
  EXPECT_NE(
      refusal(f).find("several depth image topics: /a/depth (16UC1), /b/depth (32FC1); choose one with --depth-topic"),
      std::string::npos)
      << refusal(f);
  perception::DatasetOptions chosen;
  chosen.depth_topic = "/b/depth";
  const perception::Dataset d = perception::openDataset(f, chosen);  // its camera_info: the sibling /b/camera_info
  ASSERT_EQ(d.frames.size(), 1u);
  EXPECT_NEAR(perception::readFrame(d, 0).points[0].z(), 2.0, 1e-4);
  chosen.depth_topic = "/c/depth";
  EXPECT_NE(refusal(f, chosen).find("--depth-topic /c/depth: not a sensor_msgs/Image topic"), std::string::npos)
      << refusal(f, chosen);
  chosen.depth_topic = "/b/depth";
  chosen.info_topic = "/a/depth";
  EXPECT_NE(refusal(f, chosen).find("--info-topic /a/depth: not a sensor_msgs/CameraInfo topic"), std::string::npos)
      << refusal(f, chosen);
}

TEST_F(BagTest, RefusesSeveralCameraInfosWithoutOneBesideTheDepth) {
  const fs::path f = file("infos.bag");
  FixtureBag bag(f);
  bag.cameraInfo("/a/camera_info", 1.0);
  bag.cameraInfo("/b/camera_info", 1.0);
  bag.image("/c/depth", "16UC1", 1.0, "cam", 1.0);
  bag.close();
  EXPECT_NE(refusal(f).find("several camera_info topics: /a/camera_info, /b/camera_info, none beside /c/depth; choose "
                            "one with --info-topic"),
            std::string::npos)
      << refusal(f);
}

TEST_F(BagTest, RefusesATfTreeWithoutAPathToWaist) {
  const fs::path f = file("no_waist.bag");
  FixtureBag bag(f);
  bag.transform("world", "cam", 1.0, Eigen::Isometry3d::Identity(), true);
  bag.cameraInfo("/camera/depth/camera_info", 1.0);
  bag.image("/camera/depth/image_raw", "16UC1", 1.0, "cam", 1.0);
  bag.close();
  EXPECT_NE(refusal(f).find("no tf path from 'cam' to WAIST"), std::string::npos) << refusal(f);
}

TEST_F(BagTest, RefusesAnImageOfAnotherSizeThanItsCamera) {
  const fs::path f = file("size.bag");
  FixtureBag bag(f);
  bag.transform("WAIST", "cam", 1.0, Eigen::Isometry3d::Identity(), true);
  bag.cameraInfo("/camera/depth/camera_info", 1.0, 640, 480);
  bag.image("/camera/depth/image_raw", "16UC1", 1.0, "cam", 1.0);
  bag.close();
  EXPECT_NE(refusal(f).find("the image is 64x48 but its camera_info says 640x480"), std::string::npos) << refusal(f);
}

// The rendered recordings as bags (cellplan-record --bag) against their TUM folders. In metres
// (32FC1) the bag holds the depth as measured and perceives to the scene of its folder. In
// millimetres (16UC1, as a Kinect's driver records) every reading is the folder's rounded to
// the millimetre, by at most half of one.
class RecordingAsBag : public ::testing::TestWithParam<std::string> {
 protected:
  fs::path recording() const { return test::datasetsDir() / "recordings" / GetParam(); }
  fs::path bagFile(const std::string& units) const {
    return fs::temp_directory_path() /
           ("cellplan_recording_" + std::to_string(::getpid()) + "_" + GetParam() + "_" + units + ".bag");
  }
};

TEST_P(RecordingAsBag, InMillimetresHoldsEveryReadingToHalfAMillimetre) {
  const fs::path bag = bagFile("mm");
  recorder::writeRecordingBag(recording(), bag, recorder::BagDepth::Millimetres);
  const perception::Dataset tum = perception::openDataset(recording());
  const perception::Dataset from_bag = perception::openDataset(bag);
  ASSERT_EQ(from_bag.frames.size(), tum.frames.size());
  for (std::size_t f = 0; f < tum.frames.size(); f += tum.frames.size() - 1) {  // the first and the last
    const perception::PointCloud a = perception::readFrame(tum, f), b = perception::readFrame(from_bag, f);
    ASSERT_EQ(b.size(), a.size());
    EXPECT_EQ(b.validCount(), a.validCount());
    double worst = 0.0;
    for (std::size_t i = 0; i < a.size(); ++i)
      if (a.points[i].allFinite()) worst = std::max(worst, double(std::abs(b.points[i].z() - a.points[i].z())));
    EXPECT_LE(worst, 0.5e-3 + 1e-6) << "frame " << f;  // float z of a 4 m reading: 0.5 um
  }
  fs::remove(bag);
}

TEST_P(RecordingAsBag, InMetresPerceivesToTheSceneOfItsTumFolder) {
  const fs::path bag = bagFile("m");
  recorder::writeRecordingBag(recording(), bag, recorder::BagDepth::Metres);
  const perception::Dataset tum = perception::openDataset(recording());
  const perception::Dataset from_bag = perception::openDataset(bag);
  ASSERT_EQ(from_bag.frames.size(), tum.frames.size());
  EXPECT_EQ(from_bag.frames_skipped, 0u);
  for (std::size_t i = 0; i < tum.frames.size(); ++i) {
    EXPECT_TRUE(from_bag.frames[i].camera_pose->isApprox(*tum.frames[i].camera_pose, 1e-9)) << "frame " << i;
    EXPECT_EQ(from_bag.frames[i].timestamp, tum.frames[i].timestamp) << "frame " << i;
  }
  ASSERT_TRUE(from_bag.joint_states);
  EXPECT_EQ(from_bag.joint_states->names, tum.joint_states->names);

  perception::PerceptionOptions options;
  options.robot_filter.robot = test::hironx();
  const perception::PerceivedCell a = perception::perceive(tum, options);
  const perception::PerceivedCell b = perception::perceive(from_bag, options);  // reads the bag's frames
  fs::remove(bag);
  EXPECT_EQ(b.stats.points_in, a.stats.points_in);
  EXPECT_EQ(b.stats.points_robot, a.stats.points_robot);  // the joint angles from /joint_states
  ASSERT_EQ(b.scene.support_surfaces.size(), a.scene.support_surfaces.size());
  for (std::size_t i = 0; i < a.scene.support_surfaces.size(); ++i) {
    const geometry::SupportSurface &s = a.scene.support_surfaces[i], &t = b.scene.support_surfaces[i];
    EXPECT_EQ(t.id, s.id);
    EXPECT_NEAR(t.height, s.height, 1e-3) << s.id;
    EXPECT_NEAR(t.offset, s.offset, 1e-3) << s.id;
    EXPECT_NEAR(t.area_m2, s.area_m2, 1e-3 * s.area_m2) << s.id;
    ASSERT_EQ(t.polygon.size(), s.polygon.size()) << s.id;
    for (std::size_t c = 0; c < s.polygon.size(); ++c)
      EXPECT_LE((t.polygon[c] - s.polygon[c]).norm(), 1e-3) << s.id << " corner " << c;
  }
  EXPECT_EQ(b.scene.obstacles.size(), a.scene.obstacles.size());
}

INSTANTIATE_TEST_SUITE_P(Recordings, RecordingAsBag, ::testing::Values("paper_cell", "tray_cell"));

}  // namespace
}  // namespace cellplan
