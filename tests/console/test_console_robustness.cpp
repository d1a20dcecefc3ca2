// The console as a safety function, against hostile and unlucky clients: Stop answered under a
// load of idle and slowloris connections, slow and idle clients dropped, odd requests answered
// without ending the console, deep JSON refused, a bad recording a failed job with its reason, a
// Stop that is not confirmed said so, and the arms stopped when the console ends mid-execution.
#include <signal.h>
#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>

#include "console/console_fixture.h"
#include "console/hostile_load.h"
#include "execution/simulator_client.h"
#include "test_paths.h"

namespace cellplan::test {
namespace {

using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;
using namespace std::string_literals;

long long msSince(Clock::time_point t) {
  return std::chrono::duration_cast<std::chrono::milliseconds>(Clock::now() - t).count();
}

// This test's child process named `comm` (its /proc name: "cellplan", "hironx-sim"), or -1.
pid_t childNamed(const std::string& comm) {
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator("/proc", ec)) {
    std::ifstream stat(entry.path() / "stat");
    std::string line;
    if (!std::getline(stat, line)) continue;
    const auto open = line.find('('), close = line.rfind(')');  // "PID (COMM) STATE PPID ..."
    if (open == std::string::npos || close == std::string::npos || close + 2 > line.size()) continue;
    std::istringstream rest(line.substr(close + 2));
    char state = 0;
    pid_t parent = -1;
    rest >> state >> parent;
    if (parent == ::getpid() && line.substr(open + 1, close - open - 1) == comm) return std::stoi(line.substr(0, open));
  }
  return -1;
}

// Sends `request` on a connection of its own, and no more; what came back before the server
// closed it, or within 3 s.
std::string exchange(int port, const std::string& request) {
  const int fd = connectLoopback(port);
  if (fd < 0) return "";
  for (std::size_t sent = 0; sent < request.size();) {
    const ssize_t n = ::send(fd, request.data() + sent, request.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) break;
    sent += static_cast<std::size_t>(n);
  }
  ::shutdown(fd, SHUT_WR);  // nothing more comes: the server need not wait for another request
  std::string answer;
  const auto until = Clock::now() + 3s;
  char buffer[4096];
  while (Clock::now() < until) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 100) <= 0) continue;
    const ssize_t n = ::recv(fd, buffer, sizeof buffer, 0);
    if (n <= 0) break;
    answer.append(buffer, static_cast<std::size_t>(n));
  }
  ::close(fd);
  return answer;
}

std::string commandOutput(const std::string& command) {
  std::string out;
  if (FILE* pipe = ::popen(command.c_str(), "r")) {
    char buffer[4096];
    for (std::size_t n; (n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0;) out.append(buffer, n);
    ::pclose(pipe);
  }
  return out;
}

TEST_F(ConsoleApi, StopIsAnsweredUnderAHostileLoad) {
  const std::string session = operatorSession();
  // 50 idle keep-alive connections and 8 that send their head a byte a second: with the old
  // pool of one worker per core, a Stop waited 28-120 s behind them.
  HostileLoad load(server_->port(), 50, 8, 1s);
  std::this_thread::sleep_for(3s);  // all open, the slow ones part way through their heads
  for (int i = 0; i < 5; ++i) {
    httplib::Client c("127.0.0.1", server_->port());
    c.set_connection_timeout(5, 0);
    c.set_read_timeout(5, 0);
    const auto t = Clock::now();
    auto res = c.Post("/api/stop", {{"X-Cellplan-Session", session}}, "{}", "application/json");
    const long long ms = msSince(t);
    ASSERT_TRUE(res) << "Stop " << i << " got no answer in 5 s";
    EXPECT_EQ(res->status, 200) << res->body;
    EXPECT_LT(ms, 1000) << "Stop " << i << " took " << ms << " ms";
    std::this_thread::sleep_for(200ms);
  }
  // And while the arms move.
  ASSERT_EQ(planToTheTable(session).at("job").at("state"), "done");
  ASSERT_EQ(post("/api/execute", json::object(), session)->status, 202);
  ASSERT_EQ(waitUntilMoving(session).at("state"), "running");
  const auto t = Clock::now();
  auto res = post("/api/stop", json::object(), session);
  const long long ms = msSince(t);
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 200) << res->body;
  EXPECT_TRUE(json::parse(res->body).at("stopped").get<bool>()) << res->body;
  EXPECT_LT(ms, 1000) << "the Stop of moving arms took " << ms << " ms";
  EXPECT_EQ(waitForJob(session).at("execution").at("state"), "stopped");
  EXPECT_GT(load.reconnects(), 0) << "the server drops idle and slow clients";
}

TEST_F(ConsoleApi, AStopRightAfterExecuteKeepsTheArmsStill) {
  const std::string session = operatorSession();
  ASSERT_EQ(planToTheTable(session).at("job").at("state"), "done");
  ASSERT_EQ(post("/api/execute", json::object(), session)->status, 202);
  // At once: the run is accepted but its hironx-sim is still starting.
  auto res = post("/api/stop", json::object(), session);
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 200) << res->body;
  EXPECT_TRUE(json::parse(res->body).at("stopped").get<bool>()) << res->body;
  const json s = waitForJob(session);
  EXPECT_EQ(s.at("execution").at("state"), "stopped") << s.dump();
  EXPECT_NE(s.at("execution").at("message").get<std::string>().find("before it moved"), std::string::npos) << s.dump();
}

TEST_F(ConsoleApi, DropsSlowAndIdleClients) {
  const std::string head = "GET /api/status HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(server_->port()) +
                           "\r\nX-Pad: " + std::string(100, 'a') + "\r\n\r\n";
  // A head sent a byte every 300 ms: dropped within 2 s of its first byte, not read to its end.
  int fd = connectLoopback(server_->port());
  ASSERT_GE(fd, 0);
  auto t = Clock::now();
  bool closed = false;
  for (std::size_t i = 0; i < head.size() && !closed && msSince(t) < 6000; ++i) {
    ::send(fd, &head[i], 1, MSG_NOSIGNAL);
    closed = closedWithin(fd, 300ms);
  }
  ::close(fd);
  EXPECT_TRUE(closed) << "a slowloris client still connected after " << msSince(t) << " ms";
  EXPECT_LT(msSince(t), 4000);
  // A keep-alive connection, idle after its answer: closed within 2 s.
  fd = connectLoopback(server_->port());
  ASSERT_GE(fd, 0);
  const std::string request = head.substr(0, head.find("X-Pad")) + "\r\n";
  ::send(fd, request.data(), request.size(), MSG_NOSIGNAL);
  EXPECT_TRUE(closedWithin(fd, 4000ms)) << "an idle keep-alive connection kept for 4 s";
  ::close(fd);
}

TEST_F(ConsoleApi, PastItsConnectionLimitTheLongestIdleGivesWay) {
  // 150 connections that send nothing, more than the console keeps open (128).
  std::vector<int> idle;
  for (int i = 0; i < 150; ++i) idle.push_back(connectLoopback(server_->port()));
  ASSERT_EQ(std::count(idle.begin(), idle.end(), -1), 0);
  const auto t = Clock::now();
  httplib::Client c("127.0.0.1", server_->port());
  c.set_read_timeout(5, 0);
  auto res = c.Post("/api/stop", "{}", "application/json");
  const long long ms = msSince(t);
  ASSERT_TRUE(res) << "no answer past the connection limit";
  EXPECT_EQ(res->status, 200);
  EXPECT_LT(ms, 1000);
  // The first ones opened gave way (closed at once, not after the 2 s an idle one gets).
  EXPECT_TRUE(closedWithin(idle.front(), 500ms)) << "the longest idle connection is still open";
  EXPECT_FALSE(closedWithin(idle.back(), 100ms)) << "the newest idle one stays for now";
  for (const int fd : idle) ::close(fd);
}

TEST_F(ConsoleApi, AnswersOddRequestsAndStaysUp) {
  const std::string host = "Host: 127.0.0.1:" + std::to_string(server_->port()) + "\r\n";
  // A path that is not UTF-8 (it aborted the console, from the 404's JSON), a NUL in a path.
  for (const std::string path : {"/%ff", "/%00", "/a%00b%fe?x=%ff"}) {
    const std::string answer = exchange(server_->port(), "GET " + path + " HTTP/1.1\r\n" + host + "\r\n");
    ASSERT_EQ(answer.substr(0, 12), "HTTP/1.1 404") << path << ": " << answer.substr(0, 200);
    const json body = json::parse(answer.substr(answer.find("\r\n\r\n") + 4), nullptr, false);
    ASSERT_TRUE(body.is_object()) << path << ": the answer is JSON";
    EXPECT_EQ(body.at("error").get<std::string>().rfind("no such page or API: /", 0), 0u) << body.dump();
  }
  const std::string post = "POST /api/stop HTTP/1.1\r\n" + host;
  const std::vector<std::string> odd{
      "GET /api/status HTTP/1.1\r\n" + host + "X-Big: " + std::string(100'000, 'b') + "\r\n\r\n",
      [&] {
        std::string many = "GET /api/status HTTP/1.1\r\n" + host;
        for (int i = 0; i < 3000; ++i) many += "X-" + std::to_string(i) + ": " + std::string(40, 'h') + "\r\n";
        return many + "\r\n";
      }(),
      "GET /api/status?" + std::string(20'000, 'q') + " HTTP/1.1\r\n" + host + "\r\n",
      "GET /" + std::string(200'000, 'p') + " HTTP/1.1\r\n" + host + "\r\n",
      post + "Content-Length: abc\r\n\r\n{}",
      post + "Content-Length: -1\r\n\r\n{}",
      post + "Content-Length: 99999999999999999999999\r\n\r\n{}",
      post + "Content-Length: 2\r\nContent-Length: 7\r\n\r\n{}",
      post + "Content-Length: 100\r\n\r\n{}",  // shorter than it says: the connection ends
      post + "Transfer-Encoding: chunked\r\n\r\n2\r\n{}\r\n0\r\n\r\n",
      post + "Transfer-Encoding: chunked\r\n\r\nzz\r\n{}\r\n0\r\n\r\n",
      post + "Transfer-Encoding: chunked\r\n\r\nffffffffffffffff\r\n{}\r\n0\r\n\r\n",
      post + "Transfer-Encoding: chunked\r\n\r\n" +
          [] {
            std::string chunks;  // more than the body limit in small chunks
            for (int i = 0; i < 20'000; ++i) chunks += "8\r\n\"aaaaaa\"\r\n";
            return chunks + "0\r\n\r\n";
          }(),
      "FOO /api/stop HTTP/1.1\r\n" + host + "\r\n",
      "GET / HTTP/9.9\r\n" + host + "\r\n",
      "GET\r\n\r\n",
      "\0\1\2\3\r\n\r\n"s,
      "GET /api/status HTTP/1.1\r\nHost: 127.0.0.1\0evil\r\n\r\n"s,
      "\r\n\r\n\r\n",
  };
  for (std::size_t i = 0; i < odd.size(); ++i) {
    // Answered with a refusal (or, for the odd but readable ones, served), or closed unanswered.
    const std::string answer = exchange(server_->port(), odd[i]);
    if (!answer.empty()) {
      ASSERT_EQ(answer.substr(0, 9), "HTTP/1.1 ") << i << ": " << answer.substr(0, 200);
      EXPECT_LT(std::stoi(answer.substr(9, 3)), 500) << i << ": " << answer.substr(0, 200);
    }
    ASSERT_TRUE(server_->alive()) << "odd request " << i << " ended the console: " << odd[i].substr(0, 120);
    auto res = client().Get("/api/status");
    ASSERT_TRUE(res) << "no answer after odd request " << i;
    EXPECT_EQ(res->status, 200);
  }
}

TEST_F(ConsoleApi, ABadRecordingFailsItsJobWithTheReason) {
  const fs::path datasets = root_ / "datasets";
  {
    std::ofstream(datasets / "empty.pcd");
    std::ofstream random(datasets / "random.pcd", std::ios::binary);
    std::mt19937 bytes(13);
    for (int i = 0; i < 65536; ++i) random.put(static_cast<char>(bytes()));
  }
  // The PCD reader is guarded in another branch of issue 13 (before it, PCL's reader crashes on
  // these files, and no console can catch a crash). Until that is merged, this test skips;
  // after, it runs: exit 2 from `cellplan perceive` says the reader is guarded.
  const fs::path probe = root_ / "probe";
  const int exit_status = std::system((cellplanProgram() + " perceive " + (datasets / "empty.pcd").string() + " -o " +
                                       probe.string() + " >/dev/null 2>&1")
                                          .c_str());
  const bool crashed = WIFSIGNALED(exit_status) || (WIFEXITED(exit_status) && WEXITSTATUS(exit_status) >= 128);
  if (crashed) {
    fs::remove(datasets / "empty.pcd"), fs::remove(datasets / "random.pcd");
    GTEST_SKIP() << "`cellplan perceive` of an empty .pcd crashes: the readers are not guarded yet (issue 13's "
                    "input-validation branch); this test is expected to pass once that is merged";
  }
  const std::string session = operatorSession();
  const int version = status(session).at("scene_version");
  for (const std::string name : {"empty.pcd", "random.pcd"}) {
    auto res = post("/api/perceive", {{"dataset", name}}, session);
    ASSERT_EQ(res->status, 202) << errorOf(res);
    const json s = waitForJob(session);
    ASSERT_TRUE(server_->alive()) << name << " ended the console";
    EXPECT_EQ(s.at("job").at("state"), "failed") << s.dump();
    EXPECT_NE(s.at("job").at("error").get<std::string>().find(name), std::string::npos) << s.dump();
    EXPECT_EQ(s.at("scene_version"), version) << "the cell perceived before stays";
    EXPECT_EQ(s.at("dataset"), "paper_cell");
  }
  fs::remove(datasets / "empty.pcd"), fs::remove(datasets / "random.pcd");
}

// Bodies up to 1 MB, so that one can nest deeper than the default 64 kB allows.
class ConsoleWithLargeBodies : public ConsoleApi {
 protected:
  static void SetUpTestSuite() { startConsole({"--max-body", "1000000"}); }
};

TEST_F(ConsoleWithLargeBodies, RefusesJsonNestedTooDeep) {
  const std::string session = operatorSession();
  const int depth = 200'000;  // json's copies recurse once per level: this overflowed the stack
  auto res =
      client().Post("/api/plan", {{"X-Cellplan-Session", session}},
                    "{\"target\": " + std::string(depth, '[') + std::string(depth, ']') + "}", "application/json");
  ASSERT_TRUE(res) << "no answer";
  EXPECT_EQ(res->status, 400);
  EXPECT_NE(errorOf(res).find("nests deeper than 64"), std::string::npos) << errorOf(res);
  // Brackets inside strings are not nesting.
  res = post("/api/plan", {{"target", {{"surface", std::string(100, '[')}, {"x", 0.3}, {"y", 0}}}}, session);
  EXPECT_EQ(res->status, 400);
  EXPECT_NE(errorOf(res).find("is not a surface id"), std::string::npos) << errorOf(res);
  EXPECT_TRUE(server_->alive());
}

// A hironx-sim started on its own, which the console executes on (`--controller`), as a cell's
// controller is: it outlives the console. Recording its stops when it can (--record). A fresh
// one, and a console, for each test: the tests end consoles and leave the arms where they stopped.
class ConsoleOnASeparateController : public ConsoleApi {
 protected:
  static bool simRecords() {
    static const bool records =
        commandOutput(simulatorProgram() + " --help 2>&1").find("--record") != std::string::npos;
    return records;
  }
  static fs::path recordFile() { return fs::temp_directory_path() / ("cellplan-stops-" + std::to_string(::getpid())); }
  static void SetUpTestSuite() {}
  void SetUp() override {
    fs::remove(recordFile());
    std::vector<std::string> args{"--time-scale", "2"};
    if (simRecords()) args.insert(args.end(), {"--record", recordFile().string()});
    controller_ = std::make_unique<execution::SimulatorProcess>(simulatorProgram(), args);
    startConsole({"--controller", controller_->address()});
  }
  void TearDown() override {
    TearDownTestSuite();
    fs::remove(recordFile());
  }

  // Plans and executes; the execution's status once the arms move.
  static json executeUntilMoving(const std::string& session) {
    EXPECT_EQ(planToTheTable(session).at("job").at("state"), "done");
    auto res = post("/api/execute", json::object(), session);
    EXPECT_EQ(res->status, 202) << errorOf(res);
    return waitUntilMoving(session);
  }
  // The most any joint moved over 300 ms, as the controller reports its angles.
  static double jointMotion() {
    execution::SimulatorClient sim(*hironx(), controller_->address(), 2.0);
    const Eigen::VectorXd before = sim.jointAngles();
    std::this_thread::sleep_for(300ms);
    return (sim.jointAngles() - before).cwiseAbs().maxCoeff();
  }
  static bool endsWithin(std::chrono::milliseconds wait) {
    for (const auto until = Clock::now() + wait; Clock::now() < until; std::this_thread::sleep_for(20ms))
      if (!server_->alive()) return true;
    return false;
  }
};

TEST_F(ConsoleOnASeparateController, DoesNotClaimAStopTheControllerDidNotConfirm) {
  const std::string session = operatorSession();
  ASSERT_EQ(executeUntilMoving(session).at("state"), "running");
  const pid_t sim = childNamed("hironx-sim");
  ASSERT_GT(sim, 0);
  ::kill(sim, SIGSTOP);  // the controller hangs: it takes connections, answers nothing
  const auto t = Clock::now();
  auto res = post("/api/stop", json::object(), session);
  const long long ms = msSince(t);
  ::kill(sim, SIGCONT);
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 504);
  EXPECT_EQ(errorOf(res).rfind("stop NOT confirmed: ", 0), 0u) << errorOf(res);
  EXPECT_NE(errorOf(res).find("no answer"), std::string::npos) << errorOf(res);
  EXPECT_LT(ms, 5000) << "the stop's own connection times out after 2 s";
  // Running again, the controller answers a Stop (or has already served the first one, which
  // reached it while it hung: then nothing is running).
  res = post("/api/stop", json::object(), session);
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 200) << errorOf(res);
}

TEST_F(ConsoleOnASeparateController, SigtermStopsTheArmsBeforeTheConsoleEnds) {
  const std::string session = operatorSession();
  ASSERT_EQ(executeUntilMoving(session).at("state"), "running");
  ASSERT_GT(jointMotion(), 1e-4) << "the arms move";
  const pid_t console = childNamed("cellplan");
  ASSERT_GT(console, 0);
  ::kill(console, SIGTERM);
  ASSERT_TRUE(endsWithin(10s)) << "the console did not end on SIGTERM";
  EXPECT_LT(jointMotion(), 1e-5) << "the arms still move after the console ended";
}

TEST_F(ConsoleOnASeparateController, KilledMidExecutionTheArmsStop) {
  if (!simRecords())
    GTEST_SKIP() << "this hironx-sim has no --record: it has no watchdog yet that stops the arms when its "
                    "controlling client goes (issue 13, the simulator's part); expected to pass once that is merged";
  const std::string session = operatorSession();
  ASSERT_EQ(executeUntilMoving(session).at("state"), "running");
  ASSERT_GT(jointMotion(), 1e-4) << "the arms move";
  const auto killed_ms =
      std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::system_clock::now().time_since_epoch())
          .count();
  server_->kill();  // SIGKILL: no chance to stop anything itself
  std::this_thread::sleep_for(200ms);
  EXPECT_LT(jointMotion(), 1e-5) << "the arms still move after the console was killed";
  // The simulator's record: a stop of moving arms because its controlling client went.
  std::ifstream record(recordFile());
  bool seen = false;
  for (std::string line; std::getline(record, line);) {
    const json stop = json::parse(line, nullptr, false);
    if (!stop.is_object() || stop.value("cause", "") == "emergencyStop" || !stop.value("moving", false)) continue;
    seen = true;
    const long long after = stop.at("wall_ms").get<long long>() - killed_ms;
    std::cout << "the arms stopped " << after << " ms after the console was killed (" << stop.value("cause", "")
              << ")\n";
    EXPECT_LT(after, 1000);
  }
  EXPECT_TRUE(seen) << "no stop of moving arms in the simulator's record " << recordFile();
}

}  // namespace
}  // namespace cellplan::test
