// The PCD reader (perception/src/pcd_file.h) reads what PCL's reader reads (pcd_reference.h): on the
// real Kinect recordings in ../shared (skipped when absent), on those re-encoded by PCL in its other
// encodings, and on clouds of every field layout PCL writes here in ascii, binary and
// binary_compressed, organised and not, with NaN and infinite points. Plus the reader's own refusals
// of data PCL's reader would have taken in.
#include <gtest/gtest.h>
#include <pcl/point_types.h>
#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <random>

#include "geometry/errors.h"
#include "pcd_reference.h"
#include "test_support.h"

namespace cellplan::test {
namespace {

namespace fs = std::filesystem;

void expectSameAsPcl(const fs::path& file) {
  const std::optional<PclPcd> pcl = readWithPcl(file);
  ASSERT_TRUE(pcl) << file << ": PCL does not read it";
  EXPECT_EQ(differenceFromPcl(perception::readPcdFile(file), *pcl), "") << file;
}

class PcdFiles : public ::testing::Test {
 protected:
  fs::path dir = fs::temp_directory_path() /
                 ("cellplan_pcd_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "_" +
                  std::to_string(::getpid()));
  void SetUp() override { fs::create_directories(dir); }
  void TearDown() override {
    std::error_code ec;
    if (!HasFailure()) fs::remove_all(dir, ec);  // a file read otherwise than PCL reads it stays
  }
  // `cloud` written by PCL in each encoding, each file compared.
  void expectEveryEncodingAsPcl(const pcl::PCLPointCloud2& cloud, const Eigen::Vector4f& origin,
                                const Eigen::Quaternionf& orientation, const std::string& name) {
    pcl::PCDWriter writer;
    const fs::path ascii = dir / (name + "_ascii.pcd"), binary = dir / (name + "_binary.pcd"),
                   compressed = dir / (name + "_binary_compressed.pcd");
    ASSERT_EQ(writer.writeASCII(ascii.string(), cloud, origin, orientation), 0);
    ASSERT_EQ(writer.writeBinary(binary.string(), cloud, origin, orientation), 0);
    ASSERT_EQ(writer.writeBinaryCompressed(compressed.string(), cloud, origin, orientation), 0);
    for (const fs::path& file : {ascii, binary, compressed}) expectSameAsPcl(file);
  }
};

// The recordings of ../shared/data/kinect (README there): x y z rgba and label x y z rgba, all
// binary_compressed, 640 x 480 with NaN where the sensor had no reading.
std::vector<fs::path> kinectRecordings() {
  const fs::path kinect = sharedDir() / "data/kinect";
  std::vector<fs::path> files;
  for (const char* name : {"milk_cartoon_all_small_clorox.pcd", "table_scene_mug_stereo_textured.pcd"})
    if (fs::exists(kinect / name)) files.push_back(kinect / name);
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(kinect / "mosd-learn", ec))
    if (entry.path().extension() == ".pcd") files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  return files;
}

TEST_F(PcdFiles, KinectRecordingsAsPclReadsThem) {
  const std::vector<fs::path> files = kinectRecordings();
  if (files.empty())
    GTEST_SKIP() << sharedDir() / "data/kinect"
                 << " has no PCD recordings: nothing to compare";
  for (const fs::path& file : files) expectSameAsPcl(file);
  std::cout << files.size() << " recordings read as PCL reads them\n";
}

TEST_F(PcdFiles, KinectRecordingsReEncodedAsPclReadsThem) {
  const std::vector<fs::path> files = kinectRecordings();
  // One of each layout: x y z rgba, and label first.
  const auto pick = [&](const std::string& part) {
    return std::find_if(files.begin(), files.end(),
                        [&](const fs::path& f) { return f.string().find(part) != std::string::npos; });
  };
  if (pick("milk_cartoon") == files.end() || pick("learn0") == files.end())
    GTEST_SKIP() << sharedDir() / "data/kinect"
                 << ": milk_cartoon_all_small_clorox.pcd or mosd-learn/learn0.pcd absent";
  for (const fs::path& file : {*pick("milk_cartoon"), *pick("learn0")}) {
    pcl::PCLPointCloud2 cloud;
    Eigen::Vector4f origin;
    Eigen::Quaternionf orientation;
    int version = 0;
    ASSERT_EQ(pcl::PCDReader().read(file.string(), cloud, origin, orientation, version), 0) << file;
    expectEveryEncodingAsPcl(cloud, origin, orientation, file.stem().string());
  }
}

// PCL's own point types, as the fuzz test's seeds and recorded clouds are written: savePCDFile*.
template <typename Point>
void fillPoints(pcl::PointCloud<Point>& cloud) {
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    cloud[i].x = 0.01f * static_cast<float>(i % 8);
    cloud[i].y = 0.01f * static_cast<float>(i / 8);
    cloud[i].z = 1.0f + 1e-7f * static_cast<float>(i);
    if constexpr (requires { cloud[i].rgba; }) cloud[i].rgba = 0x11223344u * static_cast<std::uint32_t>(i);
    if constexpr (requires { cloud[i].label; }) cloud[i].label = 4000000000u + static_cast<std::uint32_t>(i);
  }
  cloud[5].x = std::numeric_limits<float>::quiet_NaN();  // a missing reading
  cloud[7].getVector3fMap().setConstant(std::numeric_limits<float>::quiet_NaN());
  cloud[9].z = std::numeric_limits<float>::infinity();
  cloud.sensor_origin_ = Eigen::Vector4f(0.1f, 0.2f, 0.3f, 0.0f);
  cloud.sensor_orientation_ = Eigen::Quaternionf(Eigen::AngleAxisf(0.3f, Eigen::Vector3f::UnitZ()));
}

template <typename Point>
void expectPointTypeAsPcl(const fs::path& dir, std::uint32_t width, std::uint32_t height) {
  pcl::PointCloud<Point> cloud(width, height);
  fillPoints(cloud);
  const std::string name = std::to_string(width) + "x" + std::to_string(height) + "_" + std::to_string(sizeof(Point));
  pcl::io::savePCDFileASCII((dir / (name + "_ascii.pcd")).string(), cloud);
  pcl::io::savePCDFileBinary((dir / (name + "_binary.pcd")).string(), cloud);
  pcl::io::savePCDFileBinaryCompressed((dir / (name + "_compressed.pcd")).string(), cloud);
  for (const char* encoding : {"_ascii", "_binary", "_compressed"}) expectSameAsPcl(dir / (name + encoding + ".pcd"));
}

TEST_F(PcdFiles, PclPointTypesOrganisedAndNotAsPclReadsThem) {
  for (const auto& [w, h] : {std::pair{8u, 6u}, std::pair{48u, 1u}}) {
    expectPointTypeAsPcl<pcl::PointXYZ>(dir, w, h);
    expectPointTypeAsPcl<pcl::PointXYZRGBA>(dir, w, h);
    expectPointTypeAsPcl<pcl::PointXYZRGBL>(dir, w, h);
    expectPointTypeAsPcl<pcl::PointXYZL>(dir, w, h);
  }
}

// A random layout: x, y, z (32-bit floats), maybe a label of any type, up to three other fields of
// any type with 1 to 4 values each, in a random order; random values, some points NaN or infinite.
pcl::PCLPointCloud2 randomCloud(std::mt19937& rng) {
  const auto pick = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
  using F = pcl::PCLPointField;
  static const std::uint8_t kTypes[] = {F::INT8,   F::UINT8,   F::INT16,   F::UINT16, F::INT32,
                                        F::UINT32, F::FLOAT32, F::FLOAT64, F::INT64,  F::UINT64};
  pcl::PCLPointCloud2 cloud;
  for (const char* axis : {"x", "y", "z"}) cloud.fields.push_back(F{axis, 0, F::FLOAT32, 1});
  if (pick(0, 3) > 0) cloud.fields.push_back(F{"label", 0, kTypes[pick(0, 9)], 1});
  for (int k = pick(0, 3); k > 0; --k)
    cloud.fields.push_back(
        F{"extra" + std::to_string(k), 0, kTypes[pick(0, 9)], static_cast<std::uint32_t>(pick(1, 4))});
  std::shuffle(cloud.fields.begin(), cloud.fields.end(), rng);
  std::uint32_t offset = 0;
  for (F& f : cloud.fields) {
    f.offset = offset;
    offset += f.count * static_cast<std::uint32_t>(pcl::getFieldSize(f.datatype));
  }
  cloud.point_step = offset;
  cloud.width = static_cast<std::uint32_t>(pick(1, 12));
  cloud.height = pick(0, 1) ? 1u : static_cast<std::uint32_t>(pick(2, 6));
  cloud.row_step = cloud.point_step * cloud.width;
  cloud.data.resize(std::size_t{cloud.row_step} * cloud.height);
  for (std::size_t i = 0; i < std::size_t{cloud.width} * cloud.height; ++i) {
    std::uint8_t* point = cloud.data.data() + i * cloud.point_step;
    for (const F& f : cloud.fields)
      for (std::uint32_t c = 0; c < f.count; ++c) {
        std::uint8_t* at = point + f.offset + c * pcl::getFieldSize(f.datatype);
        // Values an ascii file states exactly (doubles take integers up to 2^53, but not PCL's
        // integer casts of a value out of range, which are undefined): floats from a few metres,
        // integers in their type's range or within +-2^31.
        const double v = std::uniform_real_distribution<double>(-3.0, 3.0)(rng);
        const auto integer = [&](double lo, double hi) {
          return std::floor(std::uniform_real_distribution<double>(lo, hi)(rng));
        };
        switch (f.datatype) {
          case F::FLOAT32: {
            const float x = pick(0, 20) == 0   ? std::numeric_limits<float>::quiet_NaN()
                            : pick(0, 30) == 0 ? -std::numeric_limits<float>::infinity()
                                               : static_cast<float>(v);
            std::memcpy(at, &x, 4);
            break;
          }
          case F::FLOAT64: {
            const double x = v;
            std::memcpy(at, &x, 8);
            break;
          }
          case F::INT8: {
            const auto x = static_cast<std::int8_t>(integer(-128, 128));
            std::memcpy(at, &x, 1);
            break;
          }
          case F::UINT8: {
            const auto x = static_cast<std::uint8_t>(integer(0, 256));
            std::memcpy(at, &x, 1);
            break;
          }
          case F::INT16: {
            const auto x = static_cast<std::int16_t>(integer(-32768, 32768));
            std::memcpy(at, &x, 2);
            break;
          }
          case F::UINT16: {
            const auto x = static_cast<std::uint16_t>(integer(0, 65536));
            std::memcpy(at, &x, 2);
            break;
          }
          case F::INT32: {
            const auto x = static_cast<std::int32_t>(integer(-2147483648.0, 2147483648.0));
            std::memcpy(at, &x, 4);
            break;
          }
          case F::UINT32: {
            const auto x = static_cast<std::uint32_t>(integer(0, 4294967296.0));
            std::memcpy(at, &x, 4);
            break;
          }
          case F::INT64: {
            const auto x = static_cast<std::int64_t>(integer(-2147483648.0, 2147483648.0));
            std::memcpy(at, &x, 8);
            break;
          }
          default: {
            const auto x = static_cast<std::uint64_t>(integer(0, 4294967296.0));
            std::memcpy(at, &x, 8);
            break;
          }
        }
      }
  }
  return cloud;
}

TEST_F(PcdFiles, EveryFieldLayoutAsPclReadsIt) {
  std::mt19937 rng(20240615);  // fixed: a failing layout is the same one on the next run
  for (int k = 0; k < 40; ++k) {
    const pcl::PCLPointCloud2 cloud = randomCloud(rng);
    const Eigen::Quaternionf orientation(
        Eigen::AngleAxisf(0.1f * static_cast<float>(k), Eigen::Vector3f(1, 2, 3).normalized()));
    expectEveryEncodingAsPcl(cloud, Eigen::Vector4f(0.01f * static_cast<float>(k), -0.5f, 1.0f, 0.0f), orientation,
                             "layout" + std::to_string(k));
    if (HasFatalFailure()) return;
  }
}

// Where PCL's reader takes in what is no cloud, this one refuses or reads the file as written.
TEST_F(PcdFiles, WhatPclWouldHaveMisread) {
  const fs::path file = dir / "cloud.pcd";
  const std::string header =
      "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 3\nHEIGHT 1\n"
      "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\n";
  const auto read = [&](const std::string& data) {
    std::ofstream(file, std::ios::binary | std::ios::trunc) << header << data;
    return perception::readPcdFile(file);
  };
  const auto refusal = [&](const std::string& data) {
    try {
      read(data);
    } catch (const geometry::InputError& e) {
      return std::string(e.what());
    }
    return std::string("read");
  };
  // A line of blanks is no point (PCL made it one at the origin and shifted the rest).
  EXPECT_EQ(read("DATA ascii\n0 0 1\n  \t\n0.5 0 1\n0 0.5 1\n").cloud.points[1], Eigen::Vector3f(0.5f, 0, 1));
  // PCL read 8 here, and 0 as a file's first value.
  EXPECT_NE(refusal("DATA ascii\n0 0 1\n0x1p3 0 1\n0 0.5 1\n").find("point 1: '0x1p3' is not a number"),
            std::string::npos);
  // PCL split at spaces, tabs and carriage returns only, and made a zero point of this line.
  EXPECT_NE(refusal("DATA ascii\n0 0 1\n0.5 0\v1\n0 0.5 1\n").find("point 1: '0\\x0b1' is not a number"),
            std::string::npos)
      << refusal("DATA ascii\n0 0 1\n0.5 0\v1\n0 0.5 1\n");
  // A header written twice: PCL parsed on and took the second one's word for the data.
  EXPECT_NE(refusal("DATA binary\n" + header + "DATA binary\n" + std::string(36, '\0'))
                .find("a header line (# .PCD) after DATA"),
            std::string::npos);
  EXPECT_NE(refusal("DATA binary\nWIDTH 3\n" + std::string(36, '\0')).find("a header line (WIDTH) after DATA"),
            std::string::npos);
  // Corrupt LZF data: a copy from before the start of the output.
  EXPECT_NE(refusal(std::string("DATA binary_compressed\n\x04\0\0\0\x24\0\0\0\xe0\xff\x10\x00", 35))
                .find("binary_compressed: the compressed data are corrupt at byte 0 (a copy from before the start)"),
            std::string::npos);
}

}  // namespace
}  // namespace cellplan::test
