// A bounded random fuzz campaign of every reader of user files: mutated copies of real small
// inputs (PCD ascii, binary and binary_compressed, a 16-bit depth PNG, a ROS bag, OBJ and PLY meshes,
// scene.json, task.json, camera.yaml, joint_states.txt, cell.yaml) are read in this process. Each must end in
// success or an InputError: any other exception fails the test, a crash kills it (the input that
// did it is left in the file printed at the start), an input read for longer than the time bound
// aborts it, and the resident memory at the end is printed beside the start's and bounded.
// The PCD campaigns run twice more with PCL's reader as the reference: every mutated file the
// project's reader takes, PCL's must read as the same cloud.
//
// CELLPLAN_FUZZ_SECONDS sets each campaign's duration (default 3 s; scripts/fuzz.sh runs longer
// ones), CELLPLAN_FUZZ_SEED the generator's seed: default a fixed one per campaign, so that CTest (and CI) repeats
// the same inputs; "random" for one from the clock (scripts/fuzz.sh), printed to repeat a find.
#include <gtest/gtest.h>
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <fstream>
#include <functional>
#include <iostream>
#include <mutex>
#include <random>
#include <thread>

#include "../perception/bag_fixtures.h"
#include "cell_config.h"
#include "geometry/errors.h"
#include "geometry/file_io.h"
#include "geometry/mesh_io.h"
#include "geometry/png_io.h"
#include "geometry/scene.h"
#include "perception/camera.h"
#include "perception/dataset.h"
#include "perception/joint_states.h"
#include "perception/pcd_reference.h"
#include "planning/object_model.h"
#include "planning/task.h"
#include "test_support.h"

namespace cellplan::test {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// One input read for longer than this is a hang: the largest seed reads in milliseconds.
constexpr auto kInputTimeBound = std::chrono::seconds(10);
// Resident memory may grow this much over a campaign (allocator pools, assimp's importer, PCL's
// caches) but not with the number of inputs.
constexpr long kMaxRssGrowthKb = 200 * 1024;

double envNumber(const char* name, double fallback) {
  const char* v = std::getenv(name);
  return v ? std::stod(v) : fallback;
}

// A campaign's fixed seed (test::fuzzSeed's default): made from its name (FNV-1a), the same on
// every machine.
std::uint64_t nameSeed(const std::string& name) {
  std::uint64_t h = 14695981039346656037ull;
  for (const char c : name) h = (h ^ static_cast<unsigned char>(c)) * 1099511628211ull;
  return h % 1000000007;
}

long residentKb() {
  std::ifstream statm("/proc/self/statm");
  long pages = 0, resident = 0;
  statm >> pages >> resident;
  return resident * (::sysconf(_SC_PAGESIZE) / 1024);
}

// Values that break readers that trust numbers: sizes, NaN and infinities, JSON nesting, PCD words.
const std::vector<std::string> kTokens{"0",
                                       "-1",
                                       "nan",
                                       "inf",
                                       "-inf",
                                       "1e300",
                                       "-1e300",
                                       "4294967296",
                                       "1e9",
                                       "99999999999999999999",
                                       "",
                                       "[",
                                       "{",
                                       "]]]]",
                                       "\"",
                                       "null",
                                       "true",
                                       "1.5",
                                       "x",
                                       "binary",
                                       "ascii",
                                       "binary_compressed",
                                       "F",
                                       "U",
                                       "8",
                                       "3",
                                       "\n",
                                       "2147483647",
                                       "0.0 0.0 0.0",
                                       "-0",
                                       "1e-300",
                                       "[[[[[[[[[[[["};

class Mutator {
 public:
  explicit Mutator(std::uint64_t seed) : rng_(seed) {}

  std::string mutate(const std::string& seed) {
    std::string s = seed;
    const int n = pick(1, 4);
    for (int i = 0; i < n; ++i) once(s);
    return s;
  }

 private:
  std::mt19937_64 rng_;
  int pick(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng_); }
  std::size_t at(const std::string& s) {
    return s.empty() ? 0 : std::uniform_int_distribution<std::size_t>(0, s.size() - 1)(rng_);
  }

  void once(std::string& s) {
    switch (pick(0, 5)) {
      case 0:  // flip a few bytes
        for (int k = pick(1, 8); k > 0 && !s.empty(); --k) s[at(s)] = static_cast<char>(pick(0, 255));
        break;
      case 1: {  // a word replaced by a troublesome value (most of what the readers check is words)
        const std::size_t p = at(s);
        const std::size_t start =
            s.find_last_of(" \n\t,[]{}:", p) == std::string::npos ? 0 : s.find_last_of(" \n\t,[]{}:", p) + 1;
        std::size_t end = s.find_first_of(" \n\t,[]{}:", start);
        if (end == std::string::npos) end = s.size();
        s.replace(start, end - start, kTokens[static_cast<std::size_t>(pick(0, static_cast<int>(kTokens.size()) - 1))]);
        break;
      }
      case 2:  // truncated
        s.resize(at(s));
        break;
      case 3: {  // random bytes put in
        std::string extra(static_cast<std::size_t>(pick(1, 16)), '\0');
        for (char& c : extra) c = static_cast<char>(pick(0, 255));
        s.insert(at(s), extra);
        break;
      }
      case 4: {  // a piece repeated (many more points, deeper nesting)
        const std::size_t p = at(s), len = std::min<std::size_t>(s.size() - p, static_cast<std::size_t>(pick(1, 256)));
        const std::string piece = s.substr(p, len);
        for (int k = pick(1, 64); k > 0; --k) s.insert(p, piece);
        break;
      }
      default: {  // a piece cut out
        const std::size_t p = at(s);
        s.erase(p, static_cast<std::size_t>(pick(1, 64)));
        break;
      }
    }
  }
};

// Aborts the process when one input is read for longer than kInputTimeBound.
class Watchdog {
 public:
  Watchdog() : thread_([this] { watch(); }) {}
  ~Watchdog() {
    {
      std::lock_guard lock(mutex_);
      done_ = true;
    }
    wake_.notify_all();
    thread_.join();
  }
  void started() { started_ = Clock::now().time_since_epoch().count(); }

 private:
  std::mutex mutex_;
  std::condition_variable wake_;
  bool done_ = false;
  std::atomic<Clock::rep> started_{Clock::now().time_since_epoch().count()};
  std::thread thread_;
  void watch() {
    std::unique_lock lock(mutex_);
    while (!wake_.wait_for(lock, std::chrono::milliseconds(200), [this] { return done_; })) {
      if (Clock::now() - Clock::time_point(Clock::duration(started_.load())) > kInputTimeBound) {
        std::cerr << "an input took more than " << kInputTimeBound.count() << " s: a hang\n";
        std::abort();
      }
    }
  }
};

// A campaign: `seed_file`'s bytes mutated, written to `input` (where the reader finds it, and a
// crashing input stays), and read by `read` until the duration is spent.
void campaign(const std::string& name, const fs::path& seed_file, const fs::path& input,
              const std::function<void(const fs::path&)>& read) {
  const double seconds = envNumber("CELLPLAN_FUZZ_SECONDS", 3.0);
  const std::uint64_t seed = fuzzSeed(nameSeed(name));
  const std::string original = geometry::readTextFile(seed_file);
  // Flushed: a sanitizer's abort would lose it, and with it the way to repeat the find.
  std::cout << name << ": seed " << seed << ", " << seconds << " s, input in " << input << std::endl;
  // The unspoiled input is read: a campaign whose seed fails tells nothing.
  fs::copy_file(seed_file, input, fs::copy_options::overwrite_existing);
  ASSERT_NO_THROW(read(input)) << name << ": the seed input itself is refused";
  const long rss_start = residentKb();
  Mutator mutator(seed);
  Watchdog watchdog;
  std::size_t tried = 0, refused = 0;
  const auto end = Clock::now() + std::chrono::duration<double>(seconds);
  while (Clock::now() < end) {
    std::ofstream(input, std::ios::binary | std::ios::trunc) << mutator.mutate(original);
    watchdog.started();
    ++tried;
    try {
      read(input);
    } catch (const geometry::InputError&) {
      ++refused;
    } catch (const std::exception& e) {
      FAIL() << name << ": input " << tried << " (seed " << seed << ", kept in " << input << ") threw "
             << typeid(e).name() << ": " << e.what();
    }
  }
  const long rss_end = residentKb();
  std::cout << name << ": " << tried << " inputs, " << refused << " refused, " << tried - refused
            << " read, 0 crashes, resident memory " << rss_start / 1024 << " MB at the start, " << rss_end / 1024
            << " MB at the end\n";
#ifdef __SANITIZE_ADDRESS__
  // AddressSanitizer keeps freed memory in its quarantine (256 MB) and adds its shadow: resident
  // memory tells nothing of the readers there; that run is for its overflow and use-after-free checks.
  std::cout << name << ": resident memory not bounded under AddressSanitizer\n";
#else
  EXPECT_LT(rss_end - rss_start, kMaxRssGrowthKb) << name << ": memory grew with the inputs";
#endif
}

// A folder of seeds and inputs for one test, removed after it.
class ReaderFuzz : public ::testing::Test {
 protected:
  fs::path dir;
  void SetUp() override {
    dir = fs::temp_directory_path() /
          ("cellplan_fuzz_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "_" +
           std::to_string(::getpid()));
    fs::create_directories(dir);
  }
  void TearDown() override {
    std::error_code ec;
    if (!HasFailure()) fs::remove_all(dir, ec);  // a failing input stays for reproduction
  }
  // A small organised cloud with a sensor pose, as the PCD writers PCL has write it.
  fs::path pcdSeed(const std::string& encoding) {
    pcl::PointCloud<pcl::PointXYZ> cloud(8, 6);
    for (std::size_t i = 0; i < cloud.size(); ++i)
      cloud[i] = pcl::PointXYZ(0.01f * static_cast<float>(i % 8), 0.01f * static_cast<float>(i / 8), 1.0f);
    cloud[5].x = std::numeric_limits<float>::quiet_NaN();  // a missing reading, as Kinect clouds have
    cloud.sensor_origin_ = Eigen::Vector4f(0.1f, 0.2f, 0.3f, 0.0f);
    cloud.sensor_orientation_ = Eigen::Quaternionf(Eigen::AngleAxisf(0.3f, Eigen::Vector3f::UnitZ()));
    const fs::path file = dir / ("seed_" + encoding + ".pcd");
    if (encoding == "ascii")
      pcl::io::savePCDFileASCII(file.string(), cloud);
    else if (encoding == "binary")
      pcl::io::savePCDFileBinary(file.string(), cloud);
    else
      pcl::io::savePCDFileBinaryCompressed(file.string(), cloud);
    return file;
  }
  void pcdCampaign(const std::string& encoding) {
    campaign("pcd " + encoding, pcdSeed(encoding), dir / "input.pcd",
             [](const fs::path& f) { perception::readFrame(perception::openDataset(f), 0); });
  }
};

// A line of nothing but blanks, which PCL's reader takes for a point and this one skips
// (perception/src/pcd_file.h): a file with one is no comparison.
bool hasBlankLine(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  for (std::string line; std::getline(in, line);)
    if (!line.empty() && line.find_first_not_of(" \t\r") == std::string::npos) return true;
  return false;
}

// PCL's reader reads its header on past DATA over comments, blank lines and more header lines
// (this one refuses a header line or PCL's "# .PCD" comment right after DATA, not a header line
// after another comment): where PCL's header ends elsewhere than after the first DATA line, it
// reads another file: no comparison either.
bool pclReadsAnotherHeader(const fs::path& file) {
  pcl::PCLPointCloud2 cloud;
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
  int version = 0, data_type = 0;
  unsigned int data_at = 0;
  if (pcl::PCDReader().readHeader(file.string(), cloud, origin, orientation, version, data_type, data_at) < 0)
    return false;
  std::ifstream in(file, std::ios::binary);
  for (std::string line; std::getline(in, line);)
    if (line.rfind("DATA", 0) == 0) return static_cast<std::streamoff>(data_at) != in.tellg();
  return true;
}

// Reads `file` here and, when it is taken, by PCL: a difference ends the campaign with the
// input left where it is.
void readLikePcl(const fs::path& file) {
  const perception::PcdFile ours = perception::readPcdFile(file);
  if (hasBlankLine(file) || pclReadsAnotherHeader(file)) return;
  const std::optional<PclPcd> pcl = readWithPcl(file);
  if (!pcl) throw std::runtime_error("read here, refused by PCL");
  const std::string difference = differenceFromPcl(ours, *pcl);
  if (!difference.empty()) throw std::runtime_error("read otherwise than PCL reads it: " + difference);
}

TEST_F(ReaderFuzz, PcdAscii) { pcdCampaign("ascii"); }
TEST_F(ReaderFuzz, PcdBinary) { pcdCampaign("binary"); }
TEST_F(ReaderFuzz, PcdBinaryCompressed) { pcdCampaign("binary_compressed"); }

class PcdLikePcl : public ReaderFuzz, public ::testing::WithParamInterface<std::string> {};

TEST_P(PcdLikePcl, WhatIsReadHereIsWhatPclReads) {
  // PCL's warnings on the files it reads after this reader took them are not the test's output.
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  campaign("pcd " + GetParam() + " like PCL", pcdSeed(GetParam()), dir / "input.pcd", readLikePcl);
}

INSTANTIATE_TEST_SUITE_P(Encodings, PcdLikePcl, ::testing::Values("ascii", "binary", "binary_compressed"));

TEST_F(ReaderFuzz, DepthPng) {
  geometry::Image<std::uint16_t> depth(64, 48);
  for (int v = 0; v < depth.height; ++v)
    for (int u = 0; u < depth.width; ++u) depth.at(u, v) = static_cast<std::uint16_t>(5000 + 10 * v + u);
  const fs::path seed = dir / "seed.png";
  geometry::writePng(seed, depth);
  perception::DatasetOptions options;
  options.intrinsics = perception::parseIntrinsics("52.5,52.5,31.5,23.5", "intrinsics");
  campaign("depth png", seed, dir / "input.png",
           [&](const fs::path& f) { perception::readFrame(perception::openDataset(f, options), 0); });
}

TEST_F(ReaderFuzz, Bag) {
  // Small: three 16x12 depth images with their camera_info, tf to WAIST, joint states.
  const fs::path seed = dir / "seed.bag";
  {
    FixtureBag bag(seed);
    bag.transform("WAIST", "cam", 1.0, Eigen::Isometry3d::Identity(), true);
    for (double t : {1.0, 1.1, 1.2}) {
      bag.cameraInfo("/camera/depth/camera_info", t, 16, 12, 12.0);
      bag.image("/camera/depth/image_raw", "16UC1", t, "cam", 1.0 + t, 16, 12);
      bag.jointState(t, {"J0"}, {t});
    }
    bag.close();
  }
  campaign("bag", seed, dir / "input.bag", [](const fs::path& f) {
    const perception::Dataset d = perception::openDataset(f);
    for (std::size_t i = 0; i < d.frames.size(); ++i) perception::readFrame(d, i);
  });
}

TEST_F(ReaderFuzz, ObjMesh) {
  campaign("obj", datasetsDir() / "objects/box_5x5x10.obj", dir / "input.obj",
           [](const fs::path& f) { planning::loadObject(f); });
}

TEST_F(ReaderFuzz, PlyMesh) {
  const fs::path seed = dir / "seed.ply";
  geometry::saveMesh(seed, geometry::loadMesh(datasetsDir() / "objects/box_5x5x10.obj"));
  campaign("ply", seed, dir / "input.ply", [](const fs::path& f) { planning::loadObject(f); });
}

TEST_F(ReaderFuzz, SceneJson) {
  // The tray cell's ground truth, its meshes beside the input as beside the original.
  const fs::path cell = datasetsDir() / "cells/tray_cell";
  fs::copy(cell / "meshes", dir / "meshes");
  campaign("scene.json", cell / "scene.json", dir / "input.json", [](const fs::path& f) { geometry::readScene(f); });
}

TEST_F(ReaderFuzz, TaskJson) {
  campaign("task.json", datasetsDir() / "tasks/task3_tray_to_box_upside_down.json", dir / "input.json",
           [](const fs::path& f) { planning::readTask(f); });
}

TEST_F(ReaderFuzz, CameraYaml) {
  campaign("camera.yaml", datasetsDir() / "recordings/paper_cell/camera.yaml", dir / "input.yaml",
           [](const fs::path& f) { perception::readCameraCalibration(f); });
}

TEST_F(ReaderFuzz, JointStates) {
  const auto robot = hironx();
  campaign("joint_states.txt", datasetsDir() / "recordings/paper_cell/joint_states.txt", dir / "joint_states.txt",
           [&robot](const fs::path& f) { perception::jointConfigurations(perception::readJointStates(f), *robot); });
}

TEST_F(ReaderFuzz, CellYaml) {
  campaign("cell.yaml", datasetsDir() / "cells/paper_cell/cell.yaml", dir / "input.yaml",
           [](const fs::path& f) { app::readCellSettings(f); });
}

}  // namespace
}  // namespace cellplan::test
