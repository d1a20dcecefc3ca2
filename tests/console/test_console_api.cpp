// The operator console's HTTP API, against a running `cellplan ui` on a free port: the page is
// served, recordings are read only under the datasets folder, bodies are limited, only the
// operator holding the controls changes the cell, and a plan is made, animated, executed and
// stopped on hironx-sim.
#include <fstream>

#include "console/console_fixture.h"
#include "test_paths.h"

namespace cellplan::test {
namespace {

TEST_F(ConsoleApi, ServesThePageWithEverythingItNeeds) {
  auto page = client().Get("/");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_NE(page->body.find("<script type=\"module\" src=\"app.js\">"), std::string::npos);
  // Nothing from the internet: the page's script and style are served here.
  EXPECT_EQ(page->body.find("http://"), std::string::npos);
  EXPECT_EQ(page->body.find("https://"), std::string::npos);
  auto script = client().Get("/app.js");
  ASSERT_TRUE(script);
  EXPECT_EQ(script->status, 200);
  EXPECT_EQ(script->get_header_value("Content-Type"), "text/javascript");
  EXPECT_GT(script->body.size(), 300'000u) << "three.js is bundled into app.js";
  auto missing = client().Get("/api/nothing-here");
  ASSERT_TRUE(missing);
  EXPECT_EQ(missing->status, 404);
  EXPECT_NE(errorOf(missing).find("no such"), std::string::npos);
}

TEST_F(ConsoleApi, ShowsThePerceivedCellAndTheRobot) {
  const json scene = json::parse(client().Get("/api/scene")->body);
  EXPECT_EQ(scene.at("frame"), "WAIST");
  EXPECT_EQ(scene.at("dataset"), "paper_cell");
  bool table = false;
  for (const auto& s : scene.at("support_surfaces")) table |= s.at("area_m2").get<double>() > 0.3;
  EXPECT_TRUE(table) << "the table is among the support surfaces";
  EXPECT_GE(scene.at("obstacles").size(), 5u) << "cages, box and table slabs";
  EXPECT_EQ(scene.at("object").at("pose").size(), 7u);
  EXPECT_FALSE(scene.at("object").at("faces").empty());
  // The cloud is downsampled for display: at most 60k points of 12 bytes.
  const std::string cloud = client().Get("/api/cloud")->body;
  EXPECT_EQ(cloud.size() % 12, 0u);
  EXPECT_GT(cloud.size(), 12u * 10000);
  EXPECT_LE(cloud.size(), 12u * 60000);
  const json robot = json::parse(client().Get("/api/robot")->body);
  EXPECT_GE(robot.at("links").size(), 15u);
  EXPECT_EQ(robot.at("rest").size(), 7 * robot.at("links").size());
}

// A perceived object picked to move (POST /api/object): the scene comes back with it as the object
// (source "perceived"), the plan so far gone; an object that cannot be grasped where it stands is
// a failed job that says why; an id not perceived is refused, naming those there are.
// The tray cell's recording: its cages, its tray and the box in the tray are perceived objects.
TEST_F(ConsoleApi, APerceivedObjectIsPickedToMove) {
  const std::string session = operatorSession();
  ASSERT_EQ(post("/api/perceive", {{"dataset", "tray_cell"}}, session)->status, 202);
  ASSERT_EQ(waitForJob(session).at("job").at("state"), "done");
  const json scene = json::parse(client().Get("/api/scene")->body);
  ASSERT_FALSE(scene.at("objects").empty());
  EXPECT_EQ(scene.at("object").at("source"), "task");
  auto res = post("/api/object", {{"object", "nope"}}, session);
  EXPECT_EQ(res->status, 400);
  EXPECT_NE(errorOf(res).find("no perceived object 'nope' (there are: object_0"), std::string::npos) << errorOf(res);
  EXPECT_EQ(post("/api/object", {{"object", 3}}, session)->status, 400);
  const int version = status(session).at("scene_version");
  bool picked = false;
  for (const auto& o : scene.at("objects")) {
    res = post("/api/object", {{"object", o.at("id")}}, session);
    ASSERT_EQ(res->status, 202) << errorOf(res);
    const json s = waitForJob(session);
    if (s.at("job").at("state") == "done") {
      const json now = json::parse(client().Get("/api/scene")->body);
      EXPECT_EQ(now.at("object").at("name"), o.at("id"));
      EXPECT_EQ(now.at("object").at("source"), "perceived");
      EXPECT_GT(s.at("scene_version").get<int>(), version);
      EXPECT_FALSE(s.at("has_plan").get<bool>());
      picked = true;
      break;
    }
    EXPECT_NE(s.at("job").at("error").get<std::string>().find("no perceived object can be grasped"), std::string::npos)
        << s.dump();
  }
  EXPECT_TRUE(picked) << "none of the tray cell's perceived objects could be picked";
  // The task's object again, for the tests after this one.
  ASSERT_EQ(post("/api/perceive", {{"dataset", "paper_cell"}}, session)->status, 202);
  EXPECT_EQ(waitForJob(session).at("job").at("state"), "done");
}

TEST_F(ConsoleApi, ListsOnlyRecordingsInsideTheDatasetsFolder) {
  const json list = json::parse(client().Get("/api/datasets")->body);
  std::vector<std::string> names;
  for (const auto& d : list.at("datasets")) names.push_back(d.at("name"));
  EXPECT_EQ(names, (std::vector<std::string>{"paper_cell", "tray_cell"}))
      << "not the link out of the folder, not the hidden folder";
}

TEST_F(ConsoleApi, RefusesDatasetNamesThatLeaveTheFolder) {
  const std::string session = operatorSession();
  const int version = status(session).at("scene_version");
  const std::vector<std::string> names{
      "../outside", "/etc", (root_ / "outside").string(), "escape",      "paper_cell/../../outside",
      ".hidden",    "",     "paper_cell/depth/../../..",  "nothing-here"};
  for (const std::string& name : names) {
    auto res = post("/api/perceive", {{"dataset", name}}, session);
    ASSERT_TRUE(res);
    EXPECT_EQ(res->status, 400) << name;
    EXPECT_NE(errorOf(res).find("dataset '" + name + "'"), std::string::npos) << errorOf(res);
  }
  auto not_a_name = post("/api/perceive", {{"dataset", 42}}, session);
  EXPECT_EQ(not_a_name->status, 400);
  EXPECT_EQ(status(session).at("scene_version"), version) << "nothing was perceived";
}

TEST_F(ConsoleApi, RefusesBodiesOverTheLimitAndBadRequests) {
  const std::string session = operatorSession();
  const std::string big(100 * 1024, ' ');
  auto res = client().Post("/api/plan", {{"X-Cellplan-Session", session}}, "{\"target\": {}, \"pad\": \"" + big + "\"}",
                           "application/json");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 413);
  EXPECT_NE(errorOf(res).find("too large"), std::string::npos);
  res = client().Post("/api/plan", {{"X-Cellplan-Session", session}}, "not json", "application/json");
  EXPECT_EQ(res->status, 400);
  EXPECT_NE(errorOf(res).find("not a JSON object"), std::string::npos);
  res = post("/api/plan", {{"target", {{"x", "far"}, {"y", 0}}}}, session);
  EXPECT_EQ(res->status, 400);
  EXPECT_NE(errorOf(res).find("'x'"), std::string::npos);
  res = post("/api/plan", {{"target", {{"x", 0.3}, {"y", 0}, {"yaw_deg", 400}}}}, session);
  EXPECT_EQ(res->status, 400);
  EXPECT_NE(errorOf(res).find("'yaw_deg' is out of range"), std::string::npos) << errorOf(res);
  res = post("/api/plan", {{"target", {{"surface", 7}, {"x", 0.3}, {"y", 0}}}}, session);
  EXPECT_EQ(res->status, 400) << "a surface id is a string";
  res = post("/api/plan", {{"target", {{"x", 0.3}, {"y", 0}, {"down", "sideways"}}}}, session);
  EXPECT_EQ(res->status, 400);
  EXPECT_NE(errorOf(res).find("+x -x"), std::string::npos) << errorOf(res);
  res = post("/api/plan", {{"target", {{"surface", "table; rm"}, {"x", 0.3}, {"y", 0}}}}, session);
  EXPECT_EQ(res->status, 400);
  res = post("/api/plan", {{"target", {{"x", 5.0}, {"y", 5.0}}}}, session);
  EXPECT_EQ(res->status, 400);
  EXPECT_NE(errorOf(res).find("on no perceived support surface"), std::string::npos) << errorOf(res);
  res = post("/api/execute", {{"resume", true}}, session);
  EXPECT_EQ(res->status, 409) << "nothing to resume";
}

TEST_F(ConsoleApi, OneOperatorHoldsTheControlsOthersWatch) {
  const std::string holder = operatorSession();
  const std::string watcher = newSession();
  auto res = post("/api/control", json::object(), watcher);
  EXPECT_EQ(res->status, 409);
  for (const char* path : {"/api/plan", "/api/execute", "/api/perceive"}) {
    res = post(path, {{"target", {{"x", 0.3}, {"y", -0.05}}}, {"dataset", "paper_cell"}}, watcher);
    EXPECT_EQ(res->status, 403) << path;
    EXPECT_NE(errorOf(res).find("you are watching"), std::string::npos);
  }
  res = post("/api/plan", {{"target", {{"x", 0.3}, {"y", -0.05}}}}, "");
  EXPECT_EQ(res->status, 403) << "no session, no controls";
  const json seen = status(watcher);
  EXPECT_FALSE(seen.at("operator").at("you").get<bool>());
  EXPECT_TRUE(seen.at("operator").at("held").get<bool>());
  // Stopping is for everyone.
  res = post("/api/stop", json::object(), watcher);
  EXPECT_EQ(res->status, 200);
  // When the operator gives the controls up, another can take them, and give them back.
  ASSERT_EQ(client().Delete("/api/control", {{"X-Cellplan-Session", holder}})->status, 200);
  EXPECT_EQ(post("/api/control", json::object(), watcher)->status, 200);
  EXPECT_EQ(post("/api/control", json::object(), holder)->status, 409);
  ASSERT_EQ(client().Delete("/api/control", {{"X-Cellplan-Session", watcher}})->status, 200);
  EXPECT_EQ(post("/api/control", json::object(), holder)->status, 200);
}

TEST_F(ConsoleApi, PlansAnimatesExecutesAndStops) {
  const std::string session = operatorSession();
  auto res = post("/api/plan", {{"target", {{"surface", "table"}, {"x", 0.30}, {"y", -0.05}}}}, session);
  ASSERT_EQ(res->status, 202) << errorOf(res);
  // One job at a time.
  EXPECT_EQ(post("/api/plan", {{"target", {{"x", 0.30}, {"y", -0.05}}}}, session)->status, 409);
  json s = waitForJob(session);
  ASSERT_EQ(s.at("job").at("state"), "done") << s.dump();
  ASSERT_TRUE(s.at("has_plan").get<bool>());
  const json plan = json::parse(client().Get("/api/plan")->body);
  EXPECT_EQ(plan.at("regrasps"), 0);
  ASSERT_GE(plan.at("steps").size(), 5u);
  EXPECT_EQ(plan.at("steps").front().at("kind"), "transit");
  EXPECT_FALSE(plan.at("path").empty());
  const json& links = plan.at("frames").at("links");
  ASSERT_GE(links.size(), 20u);
  EXPECT_EQ(links.size(), plan.at("frames").at("object").size());
  // The robot moves along the timeline, and the object with it.
  double moved = 0;
  for (std::size_t i = 0; i < links.front().size(); ++i)
    moved = std::max(moved, std::abs(links.front()[i].get<double>() - links[links.size() / 2][i].get<double>()));
  EXPECT_GT(moved, 0.05);
  const auto objectAt = [&](std::size_t i) { return plan.at("frames").at("object")[i]; };
  EXPECT_NE(objectAt(0), objectAt(links.size() - 1));
  for (int k = 0; k < 2; ++k)
    EXPECT_NEAR(objectAt(links.size() - 1)[k].get<double>(), plan.at("target")[k].get<double>(), 1e-3);
  EXPECT_EQ(client().Get("/api/graph.svg")->status, 200);
  EXPECT_TRUE(fs::exists(root_ / "out/plan.json"));
  EXPECT_TRUE(fs::exists(root_ / "out/trajectory.json"));

  // Execute, stop both arms while they move, resume to the end.
  res = post("/api/execute", json::object(), session);
  ASSERT_EQ(res->status, 202) << errorOf(res);
  // Stop once the page sees the arms moving.
  const json moving = waitUntilMoving(session);
  ASSERT_EQ(moving.at("state"), "running") << moving.dump();
  ASSERT_EQ(moving.at("links").size(), links.front().size()) << "live link poses while it runs";
  ASSERT_EQ(moving.at("angles").size(), json::parse(client().Get("/api/robot")->body).at("joints").size());
  res = post("/api/stop", json::object(), "");
  ASSERT_EQ(res->status, 200) << errorOf(res);
  EXPECT_TRUE(json::parse(res->body).at("stopped").get<bool>());
  s = waitForJob(session);
  const json stopped = s.at("execution");
  EXPECT_EQ(stopped.at("state"), "stopped");
  EXPECT_NE(stopped.at("message").get<std::string>().find("stopped by the operator at step"), std::string::npos);
  EXPECT_LT(stopped.at("step").get<std::size_t>(), plan.at("steps").size());
  EXPECT_EQ(post("/api/execute", {{"resume", "yes"}}, session)->status, 400);
  res = post("/api/execute", {{"resume", true}}, session);
  ASSERT_EQ(res->status, 202) << errorOf(res);
  s = waitForJob(session);
  EXPECT_EQ(s.at("job").at("state"), "done") << s.dump();
  EXPECT_EQ(s.at("execution").at("state"), "done");
  EXPECT_EQ(s.at("execution").at("step"), plan.at("steps").size());
  // The log has every step, the fault the stop made, and the step taken up again from where the
  // arms had stopped on it (not from its start).
  std::ifstream log(root_ / "out/execution.log");
  int done = 0, faults = 0, resumed = 0;
  for (std::string line; std::getline(log, line);) {
    const json j = json::parse(line);
    done += j.at("status") == "done";
    faults += j.at("status") == "fault";
    resumed += j.value("resumed", false);
  }
  EXPECT_EQ(done, static_cast<int>(plan.at("steps").size()));
  EXPECT_EQ(faults, 1);
  EXPECT_EQ(resumed, 1);
}

TEST_F(ConsoleApi, AnswersOnlyToItsOwnAddress) {
  // A page of another site that got the browser here (DNS rebinding) names another host.
  auto res = client().Get("/api/status", {{"Host", "evil.example:" + std::to_string(server_->port())}});
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 403);
  res = client().Post("/api/stop", {{"Origin", "http://evil.example"}}, "{}", "application/json");
  EXPECT_EQ(res->status, 403);
  EXPECT_NE(errorOf(res).find("another site"), std::string::npos);
  res = client().Post("/api/stop", {{"Origin", "http://127.0.0.1:" + std::to_string(server_->port())}}, "{}",
                      "application/json");
  EXPECT_EQ(res->status, 200) << "its own page";
  EXPECT_EQ(client().Get("/api/status", {{"Host", "localhost:" + std::to_string(server_->port())}})->status, 200);
}

TEST_F(ConsoleApi, SaysWhyInWordsWhenThereIsNoPlan) {
  const std::string session = operatorSession();
  // The far end of the table, out of both arms' reach.
  const json scene = json::parse(client().Get("/api/scene")->body);
  const json* table = nullptr;
  for (const auto& s : scene.at("support_surfaces"))
    if (!table || s.at("area_m2") > table->at("area_m2")) table = &s;
  ASSERT_NE(table, nullptr);
  double far_x = -1, y = 0;
  for (const auto& p : table->at("polygon"))
    if (p[0].get<double>() > far_x) far_x = p[0], y = p[1];
  auto res =
      post("/api/plan", {{"target", {{"surface", table->at("id")}, {"x", far_x - 0.04}, {"y", y * 0.5}}}}, session);
  ASSERT_EQ(res->status, 202) << errorOf(res);
  const json s = waitForJob(session);
  EXPECT_EQ(s.at("job").at("state"), "failed");
  EXPECT_NE(s.at("job").at("error").get<std::string>().find("no plan"), std::string::npos) << s.dump();
}

// On a controller of the cell's own (`--controller`), here a hironx-sim that raises a servo alarm
// after its second motion command: the page is told why the execution stopped.
class ConsoleOnItsController : public ConsoleApi {
 protected:
  static void SetUpTestSuite() {
    controller_ = std::make_unique<execution::SimulatorProcess>(
        simulatorProgram(), std::vector<std::string>{"--alarm-after", "2", "--time-scale", "20"});
    startConsole({"--controller", controller_->address()});
  }
};

TEST_F(ConsoleOnItsController, AFaultIsSaidInWords) {
  const std::string session = operatorSession();
  ASSERT_EQ(planToTheTable(session).at("job").at("state"), "done");
  auto res = post("/api/execute", json::object(), session);
  ASSERT_EQ(res->status, 202) << errorOf(res);
  const json s = waitForJob(session);
  EXPECT_EQ(s.at("job").at("state"), "failed");
  EXPECT_NE(s.at("job").at("error").get<std::string>().find("servo alarm"), std::string::npos) << s.dump();
  EXPECT_EQ(s.at("execution").at("state"), "failed");
  EXPECT_NE(s.at("execution").at("message").get<std::string>().find("servo alarm"), std::string::npos);
  EXPECT_LT(s.at("execution").at("step").get<int>(), 3) << "it stopped where the alarm came";
}

TEST(ConsoleWithoutItsController, SaysSoWhenExecuting) {
  // Port 1 on loopback: nothing listens there.
  const fs::path out = fs::temp_directory_path() / ("cellplan-console-none-" + std::to_string(::getpid()));
  execution::ServerProcess server(
      cellplanProgram(), {"ui", "--port", "0", "--config", "", "--out", out.string(), "--controller", "127.0.0.1:1"});
  httplib::Client c("127.0.0.1", server.port());
  const std::string session = json::parse(c.Post("/api/hello", "", "application/json")->body).at("session");
  const httplib::Headers h{{"X-Cellplan-Session", session}};
  ASSERT_EQ(c.Post("/api/control", h, "{}", "application/json")->status, 200);
  ASSERT_EQ(c.Post("/api/plan", h, R"({"target": {"x": 0.30, "y": -0.05}})", "application/json")->status, 202);
  json s;
  const auto settle = [&] {
    for (int i = 0; i < 300; ++i) {
      s = json::parse(c.Get("/api/status", h)->body);
      if (s.at("job").at("state") != "running") return;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  };
  settle();
  ASSERT_EQ(s.at("job").at("state"), "done") << s.dump();
  ASSERT_EQ(c.Post("/api/execute", h, "{}", "application/json")->status, 202);
  settle();
  EXPECT_EQ(s.at("job").at("state"), "failed");
  EXPECT_NE(s.at("job").at("error").get<std::string>().find("127.0.0.1:1"), std::string::npos) << s.dump();
  EXPECT_EQ(s.at("execution").at("state"), "failed");
  fs::remove_all(out);
}

}  // namespace
}  // namespace cellplan::test
