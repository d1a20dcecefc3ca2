// The run's report: its files are there, its pictures show something (not a blank page), the page
// carries everything it shows (no file or network beside it), and its plots name each joint's
// limits as the robot model has them. The page in a browser: console/web/tests/report_test.mjs.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "execution/time_parameterization.h"
#include "geometry/file_io.h"
#include "planning/task_planner.h"
#include "report.h"
#include "test_support.h"

namespace cellplan::app {
namespace {

std::string formatted(const char* format, double x) {
  char text[64];
  std::snprintf(text, sizeof text, format, x);
  return text;
}

class Report : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    setup_ = new planning::TaskSetup(
        planning::setUpTask(planning::readTask(test::datasetsDir() / "tasks/task1_right_cage_to_table.json")));
    result_ = new planning::ManipulationResult(planning::planManipulation(setup_->problem));
    ASSERT_TRUE(result_->found) << result_->reason;
    // Its own folder: CTest runs each test of this suite as a process of its own, two at a time.
    dir_ = std::filesystem::temp_directory_path() / ("cellplan_report_test_" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    ReportInput in{&setup_->scene,
                   setup_->robot.get(),
                   &result_->plan,
                   setup_->object.get(),
                   objectPath(*setup_->robot, result_->plan, setup_->task.initial_pose),
                   setup_->task.initial_pose,
                   result_->placed.T_world_object,
                   {{"planning", "style " + result_->plan.style}},
                   "",
                   execution::timingLimits(*setup_->robot),
                   nullptr,
                   test::webDir() / "report.js",
                   {},
                   ""};
    writeReport(dir_, in);
  }
  static void TearDownTestSuite() {
    std::filesystem::remove_all(dir_);
    delete result_;
    delete setup_;
  }
  static std::string html() { return geometry::readTextFile(dir_ / "report.html"); }
  static bool hasScript() { return std::filesystem::is_regular_file(test::webDir() / "report.js"); }

  static inline planning::TaskSetup* setup_ = nullptr;
  static inline planning::ManipulationResult* result_ = nullptr;
  static inline std::filesystem::path dir_;
};

TEST_F(Report, ObjectPathStartsWhereTheObjectWasAndEndsWhereThePlannerPutIt) {
  geometry::Pose placed;
  const auto path = objectPath(*setup_->robot, result_->plan, setup_->task.initial_pose, &placed);
  EXPECT_LT((path.front() - setup_->task.initial_pose.translation()).norm(), 1e-9);
  EXPECT_LT((placed.translation() - result_->placed.T_world_object.translation()).norm(), 1e-6);
}

TEST_F(Report, PicturesShowTheCellShadedAndTheObjectsPath) {
  for (const char* name : {"top.png", "front.png", "keyframes.png", "joints.png"}) {
    const cv::Mat image = cv::imread((dir_ / name).string());
    ASSERT_FALSE(image.empty()) << name;
    cv::Scalar mean, stddev;
    cv::meanStdDev(image, mean, stddev);
    std::printf("%s: %dx%d, grey-level deviation %.1f\n", name, image.cols, image.rows, stddev[0]);
    EXPECT_GT(stddev[0], 10.0) << name << " is (nearly) blank";
  }
  // The object's path is drawn in red over the view from above: some pixels are red.
  const cv::Mat top = cv::imread((dir_ / "top.png").string());
  int red = 0;
  for (int r = 0; r < top.rows; ++r)
    for (int c = 0; c < top.cols; ++c) {
      const cv::Vec3b p = top.at<cv::Vec3b>(r, c);
      red += p[2] > 150 && p[1] < 90 && p[0] < 90;
    }
  EXPECT_GT(red, 100);
  // Shaded: the robot's round links and the faces of the cell turned to the light by degrees give
  // many tones of grey-blue, where a flat line drawing has a handful of colours.
  cv::Mat grey;
  cv::cvtColor(cv::imread((dir_ / "front.png").string()), grey, cv::COLOR_BGR2GRAY);
  std::vector<int> histogram(256, 0);
  for (int r = 0; r < grey.rows; ++r)
    for (int c = 0; c < grey.cols; ++c) ++histogram[grey.at<std::uint8_t>(r, c)];
  const long used = std::count_if(histogram.begin(), histogram.end(), [&](int n) { return n > 20; });
  std::printf("front.png: %ld grey levels on more than 20 pixels\n", used);
  EXPECT_GT(used, 60);
}

TEST_F(Report, PageCarriesEverythingItShows) {
  const std::string page = html();
  const std::string document = page.substr(0, page.find("<script"));
  // Every picture inside the page: no src refers to a file beside it or to the network.
  int pictures = 0;
  for (auto at = document.find("src=\""); at != std::string::npos; at = document.find("src=\"", at + 1), ++pictures)
    EXPECT_EQ(document.compare(at + 5, 11, "data:image/"), 0) << document.substr(at, 60);
  EXPECT_EQ(document.find("href=\"http"), std::string::npos) << "no link to the network";
  EXPECT_EQ(pictures, 3) << "top, front and key frames";
  if (!hasScript())
    GTEST_SKIP() << test::webDir().string() << "/report.js is not built (the console's npm packages are missing)";
  const std::string open = "<script id=\"report-data\" type=\"application/json\">";
  const auto at = page.find(open);
  ASSERT_NE(at, std::string::npos);
  const auto end = page.find("</script>", at);
  const nlohmann::json data = nlohmann::json::parse(page.substr(at + open.size(), end - at - open.size()));
  EXPECT_EQ(data.at("plan").at("steps").size(), result_->plan.steps.size());
  EXPECT_EQ(data.at("plan").at("frames").at("links").size(), data.at("plan").at("frames").at("object").size());
  EXPECT_EQ(data.at("scene").at("support_surfaces").size(), setup_->scene.support_surfaces.size());
  EXPECT_EQ(data.at("robot").at("rest").size(), 7 * data.at("robot").at("links").size());
  EXPECT_NE(page.find("<script>", end), std::string::npos) << "the page's script follows its data";
  EXPECT_EQ(page.find("</script", end + 9), page.rfind("</script")) << "the inlined script has no early end";
}

// Without the page's script (a build without the console's npm packages) the report says why the
// 3D view is missing, and has its plots and pictures all the same.
TEST_F(Report, WithoutThePagesScriptThePageSaysSoAndKeepsThePlotsAndPictures) {
  const auto dir = dir_ / "no_script";
  std::filesystem::create_directories(dir);
  ReportInput in{&setup_->scene,
                 setup_->robot.get(),
                 &result_->plan,
                 setup_->object.get(),
                 {},
                 setup_->task.initial_pose,
                 result_->placed.T_world_object,
                 {},
                 "",
                 execution::timingLimits(*setup_->robot),
                 nullptr,
                 dir / "absent.js",
                 {},
                 ""};
  writeReport(dir, in);
  const std::string page = geometry::readTextFile(dir / "report.html");
  EXPECT_NE(
      page.find("The 3D view is not in this report: its script (" + (dir / "absent.js").string() + ") was not found"),
      std::string::npos);
  EXPECT_EQ(page.find("<script"), std::string::npos);
  EXPECT_NE(page.find("<svg class=\"joint-plots\""), std::string::npos);
  EXPECT_NE(page.find("src=\"data:image/png;base64,"), std::string::npos);
  in.limits = {};  // a report's plots need the caps the plan was timed to
  EXPECT_THROW(writeReport(dir, in), std::invalid_argument);
}

TEST_F(Report, PlotsNameEveryJointOfBothArmsWithTheRobotModelsLimits) {
  const std::string page = html();
  const geometry::RobotModel& robot = *setup_->robot;
  int panels = 0;
  for (const auto& arm : robot.arms()) {
    for (int v : robot.armGroup(arm).variables) {
      const std::string name = ">" + robot.variableName(v) + "<";
      EXPECT_NE(page.find(name), std::string::npos) << name;
      for (const std::string& limit : {formatted("upper limit %.3f rad", robot.upperLimits()[v]),
                                       formatted("lower limit %.3f rad", robot.lowerLimits()[v]),
                                       formatted("velocity limit +/-%.3f rad/s", robot.velocityLimits()[v])})
        EXPECT_NE(page.find(limit), std::string::npos) << robot.variableName(v) << ": " << limit;
      ++panels;
    }
    // The hand's opening: twice the finger joint's travel, in mm.
    const int finger = robot.groups()[*arm.hand].variables.front();
    EXPECT_NE(page.find(arm.name + " hand opening"), std::string::npos) << arm.name;
    EXPECT_NE(page.find(formatted("upper limit %.1f mm", 2000 * robot.upperLimits()[finger])), std::string::npos)
        << arm.name;
    ++panels;
  }
  // Every panel has a time cursor for the page's timeline; the plan's steps are numbered.
  std::size_t cursors = 0;
  for (auto at = page.find("class=\"cursor\""); at != std::string::npos; at = page.find("class=\"cursor\"", at + 1))
    ++cursors;
  EXPECT_GE(cursors, static_cast<std::size_t>(panels));
  EXPECT_GE(panels, 14);
}

}  // namespace
}  // namespace cellplan::app
