// The console's Stop latency under a hostile load: 50 idle keep-alive connections and 8
// slowloris ones (a header byte a second) on the console, while a plan executes on hironx-sim.
// POST /api/stop as the page sends it (the operator's session header), each on a new
// connection, timed to its answer: while the arms move (Resume between the stops) and on an idle
// robot. Prints the median, p99 and max of each.
//
//   bench_console_stop [--stops N] [--idle N] [--slow N]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "console/hostile_load.h"
#include "execution/simulator_process.h"

// Last: it brings <resolv.h>, whose _res macro breaks Eigen's headers included after it.
#include <httplib.h>

#include "test_paths.h"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

struct Console {
  int port;
  httplib::Headers session;

  json call(const std::string& method, const std::string& path, const std::string& body = "{}") const {
    httplib::Client c("127.0.0.1", port);
    c.set_read_timeout(30, 0);
    auto res = method == "GET" ? c.Get(path.c_str(), session) : c.Post(path.c_str(), session, body, "application/json");
    if (!res) throw std::runtime_error(method + " " + path + ": no answer");
    const json j = json::parse(res->body, nullptr, false);
    if (res->status >= 400) throw std::runtime_error(method + " " + path + ": " + res->body);
    return j;
  }
  json status() const { return call("GET", "/api/status"); }
  json waitForJob() const {
    for (int i = 0; i < 1200; ++i) {
      const json s = status();
      if (!s.at("job").is_null() && s.at("job").at("state") != "running") return s;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    throw std::runtime_error("the job did not end in 60 s");
  }
  // ms from sending POST /api/stop on a new connection to its answer.
  double timedStop() const {
    httplib::Client c("127.0.0.1", port);
    c.set_connection_timeout(30, 0);
    c.set_read_timeout(30, 0);
    const auto t = Clock::now();
    auto res = c.Post("/api/stop", session, "{}", "application/json");
    const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t).count();
    if (!res || res->status != 200) throw std::runtime_error("Stop: " + (res ? res->body : std::string("no answer")));
    return ms;
  }
};

void report(const char* what, std::vector<double> ms) {
  std::sort(ms.begin(), ms.end());
  const auto at = [&](double q) { return ms[std::min(ms.size() - 1, static_cast<std::size_t>(q * ms.size()))]; };
  std::printf("%-30s %4zu stops  median %7.2f ms  p90 %7.2f ms  p99 %7.2f ms  max %7.2f ms\n", what, ms.size(), at(0.5),
              at(0.9), at(0.99), ms.back());
}

}  // namespace

int main(int argc, char** argv) {
  int stops = 100, idle = 50, slow = 8;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    const int value = std::atoi(argv[i + 1]);
    if (value <= 0 || (flag != "--stops" && flag != "--idle" && flag != "--slow")) {
      std::cerr << "usage: bench_console_stop [--stops N] [--idle N] [--slow N]  (N > 0)\n";
      return 2;
    }
    (flag == "--stops" ? stops : flag == "--idle" ? idle : slow) = value;
  }
  const fs::path out = fs::temp_directory_path() / ("cellplan-bench-stop-" + std::to_string(::getpid()));
  try {
    cellplan::execution::ServerProcess server(
        cellplan::test::cellplanProgram(),
        {"ui", "--port", "0", "--config", "", "--out", out.string(), "--time-scale", "1"});
    Console console{server.port(), {}};
    console.session = {{"X-Cellplan-Session", console.call("POST", "/api/hello").at("session")}};
    console.call("POST", "/api/control");
    console.call("POST", "/api/plan", R"({"target": {"x": 0.30, "y": -0.05}})");
    if (console.waitForJob().at("job").at("state") != "done") throw std::runtime_error("no plan");

    cellplan::test::HostileLoad load(server.port(), idle, slow, std::chrono::seconds(1));
    std::this_thread::sleep_for(std::chrono::seconds(3));  // all open, the slow ones part way through their heads
    std::printf("under %d idle keep-alive + %d slowloris (a byte a second) connections:\n", idle, slow);

    std::vector<double> moving;
    while (static_cast<int>(moving.size()) < stops) {
      const json before = console.status().at("execution");
      console.call("POST", "/api/execute", before.at("state") == "stopped" ? R"({"resume": true})" : "{}");
      // Until the arms move: the page's live joint angles change.
      json seen;
      for (int i = 0; i < 500; ++i) {
        const json ex = console.status().at("execution");
        if (ex.at("state") != "running") break;
        if (ex.contains("angles") && !seen.is_null() && ex.at("angles") != seen) break;
        if (ex.contains("angles")) seen = ex.at("angles");
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
      const bool running = console.status().at("execution").at("state") == "running";
      const double ms = console.timedStop();
      if (running) moving.push_back(ms);
      console.waitForJob();
    }
    report("Stop while a plan executes:", moving);

    std::vector<double> at_rest;
    for (int i = 0; i < stops; ++i) at_rest.push_back(console.timedStop());
    report("Stop on an idle robot:", at_rest);
    std::printf("hostile connections the console closed (and were opened again): %d\n", load.reconnects());
  } catch (const std::exception& e) {
    std::cerr << "bench_console_stop: " << e.what() << "\n";
    fs::remove_all(out);
    return 1;
  }
  fs::remove_all(out);
  return 0;
}
