// Bad datasets: each gets an InputError that names the file and the problem (the command line
// turns it into exit code 2), and perceive writes nothing. OpenCV writes the PNGs in formats the
// project never writes (8-bit grey, 16-bit colour).
#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "geometry/errors.h"
#include "geometry/file_io.h"
#include "geometry/png_io.h"
#include "perception/joint_states.h"
#include "perception/perceive.h"
#include "test_support.h"

namespace cellplan::test {
namespace {

namespace fs = std::filesystem;

// A one-frame TUM dataset made from the default recording's first frame, to be spoiled per test.
class BadDataset : public ::testing::Test {
 protected:
  fs::path dir;
  fs::path source = datasetsDir() / "recordings/paper_cell";
  void SetUp() override {
    if (!fs::exists(source / "depth.txt")) GTEST_SKIP() << "default recording absent";
    dir = fs::temp_directory_path() /
          ("cellplan_bad_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir);
    fs::create_directories(dir / "depth");
    fs::copy_file(source / "camera.yaml", dir / "camera.yaml");
    const perception::Dataset d = perception::openDataset(source);
    fs::copy_file(d.frames[0].file, dir / "depth/1.png");
    write("depth.txt", "# depth\n1.0 depth/1.png\n");
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
  void write(const std::string& name, const std::string& text) { std::ofstream(dir / name) << text; }
  // The error perceive gives (empty when it succeeds), the robot filtered out as the app does.
  std::string error() {
    try {
      perception::PerceptionOptions options;
      options.robot_filter.robot = hironx();
      const auto cell = perception::perceive(perception::openDataset(dir), options);
      return "";
    } catch (const geometry::InputError& e) {
      return e.what();
    }
  }
};

TEST_F(BadDataset, TheUnspoiledCopyWorks) { EXPECT_EQ(error(), ""); }

TEST_F(BadDataset, MissingFolder) {
  fs::remove_all(dir);
  EXPECT_NE(error().find("no such file or folder"), std::string::npos);
}

TEST_F(BadDataset, MissingDepthImage) {
  fs::remove(dir / "depth/1.png");
  EXPECT_NE(error().find("depth/1.png does not exist"), std::string::npos) << error();
}

TEST_F(BadDataset, MissingCamera) {
  fs::remove(dir / "camera.yaml");
  EXPECT_NE(error().find("no camera.yaml"), std::string::npos) << error();
}

TEST_F(BadDataset, CorruptPng) {
  std::ofstream(dir / "depth/1.png", std::ios::trunc) << "\x89PNG\r\n\x1a\n this is not an image";
  EXPECT_NE(error().find("not a readable PNG"), std::string::npos) << error();
}

TEST_F(BadDataset, EightBitDepth) {
  cv::imwrite((dir / "depth/1.png").string(), cv::Mat(480, 640, CV_8U, cv::Scalar(100)));
  EXPECT_NE(error().find("8-bit depth"), std::string::npos) << error();
}

TEST_F(BadDataset, SizeNotMatchingTheIntrinsics) {
  geometry::writePng(dir / "depth/1.png", geometry::Image<std::uint16_t>(320, 240, 5000));
  EXPECT_NE(error().find("image is 320x240 but the camera is 640x480"), std::string::npos) << error();
}

TEST_F(BadDataset, NoValidDepth) {
  geometry::writePng(dir / "depth/1.png", geometry::Image<std::uint16_t>(640, 480, 0));
  EXPECT_NE(error().find("no valid depth"), std::string::npos) << error();
}

TEST_F(BadDataset, NanInAPose) {
  write("groundtruth.txt", "1.0 1 0 0.5 nan 0 0 1\n");
  EXPECT_NE(error().find("not a finite number"), std::string::npos) << error();
}

TEST_F(BadDataset, NonUnitQuaternion) {
  write("groundtruth.txt", "1.0 1 0 0.5 0.5 0.5 0.5 0.9\n");
  EXPECT_NE(error().find("norm is"), std::string::npos) << error();
}

TEST_F(BadDataset, TimestampsOutOfOrder) {
  fs::copy_file(dir / "depth/1.png", dir / "depth/2.png");
  write("depth.txt", "2.0 depth/1.png\n1.0 depth/2.png\n");
  EXPECT_NE(error().find("depth.txt:2: timestamps out of order"), std::string::npos) << error();
}

TEST_F(BadDataset, PoseMissingForAFrame) {
  write("groundtruth.txt", "5.0 1 0 0.5 0 0 0 1\n");
  EXPECT_NE(error().find("no pose within"), std::string::npos) << error();
}

TEST_F(BadDataset, TruncatedPng) {
  const std::string png = geometry::readTextFile(dir / "depth/1.png");
  std::ofstream(dir / "depth/1.png", std::ios::binary | std::ios::trunc) << png.substr(0, png.size() / 2);
  EXPECT_NE(error().find("1.png: not a readable PNG (truncated"), std::string::npos) << error();
}

TEST_F(BadDataset, ColourPng) {
  cv::imwrite((dir / "depth/1.png").string(), cv::Mat(480, 640, CV_16UC3, cv::Scalar(100, 100, 100)));
  EXPECT_NE(error().find("PNG colour type 2; a depth image is one channel"), std::string::npos) << error();
}

// joint_states.txt (perception/joint_states.h): the robot at its initial pose at the frame's time,
// spoilt by replacing `from` with `to`.
class BadJointStates : public BadDataset {
 protected:
  std::string spoilt(const std::string& from, const std::string& to) {
    const Eigen::VectorXd initial = hironx()->namedPose("initial");
    std::string text = perception::jointStatesText(*hironx(), {1.0}, {initial}, "a test");
    const std::size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from << " not in\n" << text;
    if (at != std::string::npos) text.replace(at, from.size(), to);
    write("joint_states.txt", text);
    return error();
  }
};

TEST_F(BadJointStates, TheUnspoiledFileWorks) { EXPECT_EQ(spoilt("timestamp", "timestamp"), ""); }

TEST_F(BadJointStates, AJointOfAnotherRobot) {
  EXPECT_NE(
      spoilt("HEAD_JOINT1", "NECK_JOINT").find("joint_states.txt: joint 'NECK_JOINT' is not a joint of robot 'HiroNX'"),
      std::string::npos)
      << error();
}

TEST_F(BadJointStates, AJointMissing) {
  const std::string e = spoilt(" LHAND_FINGER_JOINT0\n1.000000", "\n1.000000");
  EXPECT_NE(e.find("joint_states.txt:3: 18 fields, the header has 17"), std::string::npos) << e;
  std::string text = perception::jointStatesText(*hironx(), {1.0}, {hironx()->namedPose("initial")}, "a test");
  text.replace(text.find(" LHAND_FINGER_JOINT0"), 20, "");
  text.erase(text.rfind(' '));  // the last column
  write("joint_states.txt", text + "\n");
  EXPECT_NE(error().find("joint_states.txt: no column for joint 'LHAND_FINGER_JOINT0' of robot 'HiroNX'"),
            std::string::npos)
      << error();
}

TEST_F(BadJointStates, AMimicJoint) {
  EXPECT_NE(spoilt("LHAND_FINGER_JOINT0", "LHAND_FINGER_JOINT1").find("'LHAND_FINGER_JOINT1' is a mimic joint"),
            std::string::npos)
      << error();
}

TEST_F(BadJointStates, AJointNamedTwice) {
  EXPECT_NE(spoilt("HEAD_JOINT1", "HEAD_JOINT0").find("joint_states.txt:2: joint 'HEAD_JOINT0' named twice"),
            std::string::npos)
      << error();
}

TEST_F(BadJointStates, NoHeader) {
  EXPECT_NE(spoilt("timestamp", "time").find("joint_states.txt:2: expected the header 'timestamp JOINT...'"),
            std::string::npos)
      << error();
}

TEST_F(BadJointStates, AValueThatIsNotAFiniteNumber) {
  EXPECT_NE(spoilt("1.000000 0 0 0", "1.000000 0 nan 0").find("joint_states.txt:3: 'nan' is not a finite number"),
            std::string::npos)
      << error();
  EXPECT_NE(spoilt("1.000000 0 0 0", "1.000000 0 inf 0").find("'inf' is not a finite number"), std::string::npos)
      << error();
}

TEST_F(BadJointStates, AnAngleOutOfItsLimits) {
  // The initial pose's RARM_JOINT2 (the elbow) is -1.745 rad; its limits are [-2.758, 0].
  EXPECT_NE(spoilt(" -1.745329252 ", " 0.5 ")
                .find("joint_states.txt:3: RARM_JOINT2 = 0.5 outside [-2.75762, 0], 0.5 rad beyond"),
            std::string::npos)
      << error();
}

TEST_F(BadJointStates, TimestampsOutOfOrder) {
  const std::string line = perception::jointStatesText(*hironx(), {1.0}, {hironx()->namedPose("initial")}, "")
                               .substr(perception::jointStatesText(*hironx(), {}, {}, "").size());
  std::string later = line;
  later.replace(0, 8, "0.990000");
  EXPECT_NE(spoilt(line, line + later).find("joint_states.txt:4: timestamps out of order"), std::string::npos)
      << error();
}

TEST_F(BadJointStates, NoStateNearTheFrame) {
  EXPECT_NE(spoilt("1.000000 ", "1.500000 ").find("joint_states.txt: no joint state within 0.02 s of depth frame 1"),
            std::string::npos)
      << error();
}

TEST_F(BadDataset, CameraFileValuesOutOfRange) {
  const std::string camera = geometry::readTextFile(dir / "camera.yaml");
  const auto spoilt = [&](const std::string& key, const std::string& value) {
    std::string text = camera;
    const std::size_t at = text.find("\n" + key + ":");
    EXPECT_NE(at, std::string::npos) << key;
    text.replace(at, text.find('\n', at + 1) - at, "\n" + key + ": " + value);
    write("camera.yaml", text);
    return error();
  };
  EXPECT_NE(spoilt("fx", "-525").find("'fx': -525 is not a finite number"), std::string::npos) << error();
  EXPECT_NE(spoilt("fy", ".nan").find("'fy': nan is not a finite number"), std::string::npos) << error();
  EXPECT_NE(spoilt("width", "1000000").find("'width': 1e+06 is not a finite number in [1, 8192]"), std::string::npos)
      << error();
  EXPECT_NE(spoilt("depth_scale", "0").find("'depth_scale'"), std::string::npos) << error();
}

// A small PCD file of the given header lines and body, in the temporary folder.
class BadPcdFile : public ::testing::Test {
 protected:
  fs::path file = fs::temp_directory_path() / ("cellplan_pcd_" + std::to_string(::getpid()) + ".pcd");
  void TearDown() override { fs::remove(file); }
  std::string read(const std::string& size_lines, const std::string& data,
                   const std::string& viewpoint = "0 0 0 1 0 0 0") {
    std::ofstream(file, std::ios::binary | std::ios::trunc)
        << "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
        << size_lines << "VIEWPOINT " << viewpoint << "\n"
        << data;
    try {
      cloud = perception::readFrame(perception::openDataset(file), 0);
      return "";
    } catch (const geometry::InputError& e) {
      return e.what();
    }
  }
  perception::PointCloud cloud;
};

TEST_F(BadPcdFile, HeaderChecksBeforePclReads) {
  const std::string two = "WIDTH 2\nHEIGHT 1\nPOINTS 2\n";
  EXPECT_EQ(read(two, "DATA ascii\n0 0 1\n0.1 0 1\n"), "");
  EXPECT_NE(
      read("WIDTH 2\nHEIGHT 1\nPOINTS 3\n", "DATA ascii\n0 0 1\n0.1 0 1\n").find("POINTS 3 is not WIDTH x HEIGHT = 2"),
      std::string::npos);
  EXPECT_NE(read("WIDTH 100000\nHEIGHT 100000\nPOINTS 10000000000\n", "DATA binary\n")
                .find("WIDTH x HEIGHT = 10000000000 points"),
            std::string::npos);
  EXPECT_NE(read("WIDTH 4000000000\nHEIGHT 1\nPOINTS 4000000000\n", "DATA binary\n").find("WIDTH: '4000000000'"),
            std::string::npos);
  EXPECT_NE(read("WIDTH 10000\nHEIGHT 10000\nPOINTS 100000000\n", "DATA binary\n").find("more than 50000000"),
            std::string::npos);
  EXPECT_NE(read(two, "DATA ascii\n0 0 1\n").find("1 points of data, the header says 2"), std::string::npos);
  EXPECT_NE(read(two, "DATA ascii\n0 0 1\n0 1\n").find("point 1 has 2 values"), std::string::npos);
  EXPECT_NE(read(two, "DATA binary\n12345678").find("8 bytes of binary data, the header says 24"), std::string::npos);
  EXPECT_NE(read(two, std::string("DATA binary_compressed\n") + std::string("\x04\0\0\0\x18\0\0\0", 8) + "ab")
                .find("binary_compressed: 4 compressed bytes"),
            std::string::npos);
  EXPECT_NE(read(two, "DATA lzma\n").find("DATA 'lzma'"), std::string::npos);
}

TEST_F(BadPcdFile, ViewpointMustBeAFinitePoseWithAUnitQuaternion) {
  const std::string two = "WIDTH 2\nHEIGHT 1\nPOINTS 2\n", data = "DATA ascii\n0 0 1\n0.1 0 1\n";
  // The same file read five times gives the same answer (a NaN viewpoint gave three scenes).
  for (int i = 0; i < 5; ++i)
    EXPECT_NE(read(two, data, "nan 0 0 1 0 0 0").find("VIEWPOINT: 'nan' is not a finite number"), std::string::npos);
  EXPECT_NE(read(two, data, "0 0 0 1 0 0 0.5").find("VIEWPOINT: the quaternion's norm is 1.1"), std::string::npos);
  EXPECT_NE(read(two, data, "0 0 0 1 0 0").find("VIEWPOINT needs 7 numbers"), std::string::npos);
  EXPECT_EQ(read(two, data, "0 0 1 0 0 0 1"), "");  // turned half round z, lifted 1 m
  EXPECT_NEAR(cloud.points[1].x(), -0.1f, 1e-6);
  EXPECT_NEAR(cloud.points[1].z(), 2.0f, 1e-6);
}

TEST_F(BadPcdFile, NanPointsStayInfinitePointsAreMissingAbsurdOnesRefused) {
  const std::string three = "WIDTH 3\nHEIGHT 1\nPOINTS 3\n";
  EXPECT_EQ(read(three, "DATA ascii\n0 0 1\nnan nan nan\n0.1 0 1\n"), "");  // a Kinect cloud's missing reading
  EXPECT_EQ(cloud.validCount(), 2u);
  EXPECT_EQ(read(three, "DATA ascii\n0 0 1\ninf 0 1\n0.1 0 1\n"), "");
  EXPECT_EQ(cloud.validCount(), 2u);
  EXPECT_NE(
      read(three, "DATA ascii\n0 0 1\n1e30 0 1\n0.1 0 1\n").find("point 1 is at (1e+30, 0, 1), more than 100 m away"),
      std::string::npos);
}

TEST(BadPcd, CorruptFileIsNamed) {
  const fs::path file = fs::temp_directory_path() / "cellplan_corrupt.pcd";
  std::ofstream(file) << "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH "
                         "10\nHEIGHT 1\nPOINTS 10\nDATA binary\nshort";
  try {
    perception::readFrame(perception::openDataset(file), 0);
    FAIL() << "a truncated PCD was read";
  } catch (const geometry::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cellplan_corrupt.pcd"), std::string::npos) << e.what();
  }
  fs::remove(file);
}

}  // namespace
}  // namespace cellplan::test
