#pragma once
// `cellplan ui` on a free port with a datasets folder of its own, and the requests the page
// sends, for the console's API tests.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "execution/simulator_process.h"
#include "test_support.h"

// Last: it brings <resolv.h>, whose _res macro breaks Eigen's headers included after it.
#include <httplib.h>

namespace cellplan::test {

namespace fs = std::filesystem;
using nlohmann::json;

class ConsoleApi : public ::testing::Test {
 protected:
  // One server for the suite: perceiving the start recording takes a second.
  static void SetUpTestSuite() { startConsole({}); }
  static void startConsole(const std::vector<std::string>& extra) {
    root_ = fs::temp_directory_path() / ("cellplan-console-" + std::to_string(::getpid()));
    fs::remove_all(root_);
    const fs::path datasets = root_ / "datasets";
    fs::create_directories(datasets);
    fs::copy(datasetsDir() / "recordings/paper_cell", datasets / "paper_cell", fs::copy_options::recursive);
    fs::copy(datasetsDir() / "recordings/tray_cell", datasets / "tray_cell", fs::copy_options::recursive);
    // A link out of the folder, and a folder above it with a recording: neither may be read.
    fs::copy(datasetsDir() / "recordings/tray_cell", root_ / "outside", fs::copy_options::recursive);
    fs::create_directory_symlink(root_ / "outside", datasets / "escape");
    fs::create_directories(datasets / ".hidden");
    std::vector<std::string> args{"ui",
                                  "--port",
                                  "0",
                                  "--config",
                                  "",
                                  "--datasets",
                                  datasets.string(),
                                  "--dataset",
                                  "paper_cell",
                                  "--out",
                                  (root_ / "out").string(),
                                  "--time-scale",
                                  "4"};
    args.insert(args.end(), extra.begin(), extra.end());
    server_ = std::make_unique<execution::ServerProcess>(cellplanProgram(), args);
  }
  static void TearDownTestSuite() {
    server_.reset();
    controller_.reset();
    fs::remove_all(root_);
  }

  static httplib::Client client() {
    httplib::Client c("127.0.0.1", server_->port());
    c.set_read_timeout(30, 0);
    return c;
  }
  static std::string newSession() {
    auto res = client().Post("/api/hello", "", "application/json");
    EXPECT_TRUE(res && res->status == 200);
    return json::parse(res->body).at("session").get<std::string>();
  }
  static httplib::Result post(const std::string& path, const json& body, const std::string& session) {
    return client().Post(path.c_str(), {{"X-Cellplan-Session", session}}, body.dump(), "application/json");
  }
  static json status(const std::string& session = "") {
    auto res = client().Get("/api/status", {{"X-Cellplan-Session", session}});
    EXPECT_TRUE(res && res->status == 200);
    return json::parse(res->body);
  }
  // Waits for the job to end; its final state.
  static json waitForJob(const std::string& session) {
    for (int i = 0; i < 600; ++i) {
      const json s = status(session);
      if (!s.at("job").is_null() && s.at("job").at("state") != "running") return s;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    ADD_FAILURE() << "the job did not end in 60 s";
    return status(session);
  }
  static std::string errorOf(const httplib::Result& res) {
    if (!res) return "no answer";
    const json j = json::parse(res->body, nullptr, false);
    return j.is_object() && j.contains("error") ? j.at("error").get<std::string>()
                                                : "(no error field: " + res->body + ")";
  }
  // The operator's session, holding the controls.
  static std::string operatorSession() {
    static const std::string session = [] {
      const std::string s = newSession();
      EXPECT_EQ(post("/api/control", json::object(), s)->status, 200);
      return s;
    }();
    EXPECT_EQ(post("/api/control", json::object(), session)->status, 200);  // still ours
    return session;
  }

  // Plans the paper's task to the table in front of the robot; the job's final status.
  static json planToTheTable(const std::string& session) {
    auto res = post("/api/plan", {{"target", {{"surface", "table"}, {"x", 0.30}, {"y", -0.05}}}}, session);
    EXPECT_EQ(res->status, 202) << errorOf(res);
    return waitForJob(session);
  }
  // Waits until the page would see the arms moving: live link poses that change, and an arm
  // joint (not a finger: a step may open the hand first) 0.01 rad from where it was first seen,
  // well past the executor's tolerance for "on the step's start". The execution's status then.
  static json waitUntilMoving(const std::string& session) {
    const json joints = json::parse(client().Get("/api/robot")->body).at("joints");
    json moving, seen, first;
    for (int i = 0; i < 300; ++i) {
      moving = status(session).at("execution");
      bool arms = false;
      if (moving.contains("angles") && moving.at("angles").size() == joints.size()) {
        if (first.is_null()) first = moving.at("angles");
        for (std::size_t j = 0; j < joints.size(); ++j)
          arms = arms || (joints[j].get<std::string>().find("FINGER") == std::string::npos &&
                          std::abs(moving.at("angles")[j].get<double>() - first[j].get<double>()) > 0.01);
      }
      if (arms && moving.contains("links") && !seen.is_null() && moving.at("links") != seen) break;
      if (moving.contains("links")) seen = moving.at("links");
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return moving;
  }

  static inline fs::path root_;
  static inline std::unique_ptr<execution::ServerProcess> server_;
  static inline std::unique_ptr<execution::SimulatorProcess> controller_;  // the cell's own, when it has one
};

}  // namespace cellplan::test
