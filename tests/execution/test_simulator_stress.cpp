// hironx-sim under hostile load: a soak with misbehaving clients while a well-behaved one runs
// motion and stops it, and a bounded random protocol fuzz campaign (CELLPLAN_FUZZ_SECONDS long,
// 20 s by default; scripts/fuzz.sh runs it longer).

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <random>
#include <thread>

#include "sim_process.h"
#include "sim_socket.h"
#include "test_support.h"

namespace cellplan::execution {
namespace {

using nlohmann::json;
using test::hironx, test::RawSocket, test::SimProcess;
using Clock = std::chrono::steady_clock;

std::vector<double> rarmAt(double delta) { return test::movedFromDefault(*hironx(), "rarm", delta); }

// Misbehaving clients, each on a thread of its own, until stopped.
class Hostiles {
 public:
  explicit Hostiles(int port) : port_(port) {
    for (int i = 0; i < 8; ++i) idle_.push_back(std::make_unique<RawSocket>(port));
    for (auto hostile :
         {&Hostiles::slowWriter, &Hostiles::disconnectsMidWait, &Hostiles::garbage, &Hostiles::neverReads}) {
      threads_.emplace_back([this, hostile] {
        try {
          (this->*hostile)();
        } catch (const std::runtime_error&) {
          // It could not connect: the simulator has ended (the test's SIGTERM).
        }
      });
    }
  }
  ~Hostiles() { stop(); }
  void stop() {
    running_ = false;
    for (auto& t : threads_) t.join();
    threads_.clear();
  }

 private:
  void pause(int ms) { std::this_thread::sleep_for(std::chrono::milliseconds(ms)); }
  // One byte every 100 ms of requests that take a minute each.
  void slowWriter() {
    RawSocket s(port_);
    const std::string request = R"({"jsonrpc": "2.0", "id": 1, "method": "getJointAngles"})"
                                "\n";
    for (std::size_t k = 0; running_; ++k, pause(100)) s.send(std::string(1, request[k % request.size()]));
  }
  void disconnectsMidWait() {
    while (running_) {
      RawSocket s(port_);
      s.send(R"({"jsonrpc": "2.0", "id": 1, "method": "subscribe"})"
             "\n"
             R"({"jsonrpc": "2.0", "id": 2, "method": "waitInterpolationOfGroup", "params": {"group": "rarm"}})"
             "\n");
      pause(200);
    }
  }
  void neverReads() {
    test::NeverReadingSubscribers lazy(port_);
    while (running_) lazy.keep(), pause(50);
  }
  void garbage() {
    std::mt19937_64 rng(3);
    while (running_) {
      RawSocket s(port_);
      for (int i = 0; i < 20 && running_; ++i, pause(10)) {
        std::string bytes(rng() % 300, '\0');
        for (auto& b : bytes) b = static_cast<char>(rng() % 256);
        s.send(bytes + "\n");
      }
    }
  }

  int port_;
  std::atomic<bool> running_{true};
  std::vector<std::unique_ptr<RawSocket>> idle_;
  std::vector<std::thread> threads_;
};

TEST(SimulatorStress, SoakWithMisbehavingClientsStopsWithin100MsKeepsPaceAndEndsOnSigterm) {
  SimProcess sim({});
  Hostiles hostiles(sim.port());
  RawSocket ctl(sim.port()), stopper(sim.port());
  double worst_ms = 0.0;
  for (int i = 0; i < 50; ++i) {
    ASSERT_EQ(ctl.call("servoOn")["result"], true);  // the last stop turned it off
    ASSERT_EQ(ctl.call("setJointAnglesOfGroup",
                       {{"group", "rarm"}, {"angles", rarmAt(i % 2 ? 0.0 : 0.4)}, {"tm", 2.0}})["result"],
              true);
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    const auto t0 = Clock::now();
    const json r = stopper.call("emergencyStop", json::object(), 1.0);
    const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    ASSERT_EQ(r["result"], true) << "stop " << i << " unanswered: " << r.dump();
    EXPECT_LT(ms, 100.0) << "stop " << i;
    worst_ms = std::max(worst_ms, ms);
  }
  // Real-time pace: a 3 s motion's simulated time against the wall clock.
  ASSERT_EQ(ctl.call("servoOn")["result"], true);
  ASSERT_EQ(ctl.call("setJointAnglesOfGroup", {{"group", "rarm"}, {"angles", rarmAt(0.4)}, {"tm", 3.0}})["result"],
            true);
  const double sim0 = ctl.call("getJointAngles")["result"]["time"].get<double>();
  const auto t0 = Clock::now();
  std::this_thread::sleep_for(std::chrono::seconds(2));
  const double sim1 = ctl.call("getJointAngles")["result"]["time"].get<double>();
  const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
  EXPECT_NEAR(sim1 - sim0, wall, 0.05 * wall);
  std::cout << "50 emergency stops, the slowest answered in " << worst_ms << " ms\n";
  EXPECT_TRUE(sim.terminate(1.0)) << "SIGTERM did not end it within 1 s";
}

long rssKb(int pid) {
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(status, line);) {
    if (line.rfind("VmRSS:", 0) == 0) return std::stol(line.substr(6));
  }
  return -1;
}

// Requests as a careless or hostile client sends them: valid ones with wild values, mutated
// ones, raw bytes, deep nesting, invalid UTF-8, text numbers JSON does not have.
class RequestMaker {
 public:
  explicit RequestMaker(std::uint64_t seed) : rng_(seed) {}

  std::string next() {
    switch (rng_() % 6) {
      case 0:
        return bytes(rng_() % 300);
      case 1:
        return mutate(valid());
      case 2:
        return std::string(rng_() % 40, "[{"[rng_() % 2]) + valid();
      case 3:
        return R"({"jsonrpc": "2.0", "id": 1, "method": ")" + pick(methods()) + R"(", "params": {"tm": )" +
               pick(kTextNumbers) + R"(, "group": "\xff\xfe", "angles": [)" + pick(kTextNumbers) + "]}}";
      default:
        return valid();
    }
  }
  std::uint64_t operator()() { return rng_(); }

 private:
  static inline const std::vector<std::string> kTextNumbers{
      "NaN", "Infinity", "-Infinity", "1e400", "-1e400", "1e308", "0", "-0", "4.9e-324", "18446744073709551616",
      "1.",  ".5"};
  static const std::vector<std::string>& methods() {
    static const std::vector<std::string> m{"setJointAnglesOfGroup",
                                            "setJointAnglesSequenceOfGroup",
                                            "clearOfGroup",
                                            "setHandWidth",
                                            "getJointAngles",
                                            "servoOn",
                                            "servoOff",
                                            "isEmpty",
                                            "goInitial",
                                            "goOffPose",
                                            "subscribe",
                                            "emergencyStop",
                                            "acquireControl",
                                            "releaseControl",
                                            "waitInterpolationOfGroup",
                                            "dance",
                                            ""};
    return m;
  }
  std::string pick(const std::vector<std::string>& v) { return v[rng_() % v.size()]; }
  std::string bytes(std::size_t n) {
    std::string b(n, '\0');
    for (auto& c : b) c = static_cast<char>(rng_() % 256);
    return b;
  }
  json value() {
    switch (rng_() % 12) {
      case 0:
        return nullptr;
      case 1:
        return true;
      case 2:
        return static_cast<std::int64_t>(rng_());
      case 3:
        return std::uniform_real_distribution<double>(-10, 10)(rng_);
      case 4:
        return rng_() % 2 ? 1e308 : -1e308;
      case 5:
        return pick({"rarm", "larm", "torso", "head", "rhand", "lhand", "nope"});
      case 6:
        return json::array({0.1, -0.2, 0.3, 0.0, 0.1, 0.0});
      case 7:
        return json::array({json::array({0, 0, 0, 0, 0, 0}), json::array({0.1, 0, 0, 0, 0, 0})});
      case 8:
        return json::array({0.5, 1e9, 1e-9});
      case 9:
        return bytes(rng_() % 8);
      case 10:
        return json::object({{"nested", json::array({json::object()})}});
      default:
        return std::uniform_real_distribution<double>(0, 0.2)(rng_);
    }
  }
  std::string valid() {
    json params = json::object();
    for (const char* key : {"group", "angles", "tm", "tms", "hand", "width", "period"}) {
      if (rng_() % 2) params[key] = value();
    }
    json request{{"jsonrpc", "2.0"}, {"method", pick(methods())}, {"params", params}};
    if (rng_() % 4) request["id"] = value();
    return request.dump(-1, ' ', false, json::error_handler_t::replace);
  }
  std::string mutate(std::string s) {
    for (int k = 0, n = 1 + static_cast<int>(rng_() % 4); k < n && !s.empty(); ++k) {
      const std::size_t at = rng_() % s.size();
      switch (rng_() % 3) {
        case 0:
          s[at] = static_cast<char>(rng_() % 256);
          break;
        case 1:
          s.erase(at, 1 + rng_() % 8);
          break;
        default:
          s.insert(at, bytes(1 + rng_() % 8));
      }
    }
    return s;
  }

  std::mt19937_64 rng_;
};

TEST(SimulatorFuzz, ProtocolCampaignNeverBringsItDownNorGrowsIt) {
  const char* env = std::getenv("CELLPLAN_FUZZ_SECONDS");
  const double seconds = env ? std::atof(env) : 20.0;
  const std::uint64_t seed = test::fuzzSeed(17);
  std::cout << "protocol: seed " << seed << ", " << seconds << " s" << std::endl;
  RequestMaker maker(seed);
  SimProcess sim({"--time-scale", "50", "--idle-timeout", "1"});
  RawSocket probe(sim.port());
  ASSERT_FALSE(probe.call("getJointAngles").is_discarded());
  const long rss_start = rssKb(sim.pid());
  const auto end = Clock::now() + std::chrono::duration<double>(seconds);
  long requests = 0, bursts = 0;
  while (Clock::now() < end) {
    {
      RawSocket s(sim.port());
      const int n = 1 + static_cast<int>(maker() % 50);
      std::string burst;
      for (int i = 0; i < n; ++i, ++requests) burst += maker.next() + "\n";
      if (maker() % 4 == 0) burst += R"({"jsonrpc": "2.0", "id": 1, "method": "getJointAn)";  // a partial line
      s.send(burst);
      if (maker() % 2) s.readLine(0.01);  // now and then it reads a little
      if (maker() % 3 == 0) s.reset();    // and now and then it dies
    }
    ++bursts;
    const json r = probe.call("getJointAngles", json::object(), 2.0);
    ASSERT_TRUE(r.contains("result")) << "no answer after burst " << bursts << " (" << requests << " requests)";
  }
  ASSERT_TRUE(sim.alive()) << "the simulator died after " << requests << " requests";
  const long rss_end = rssKb(sim.pid());
  std::cout << "fuzz: " << requests << " requests in " << bursts << " bursts over " << seconds << " s; RSS "
            << rss_start << " kB at start, " << rss_end << " kB at the end\n";
  // Bounded memory: what a campaign leaves behind is its last connections' buffers at most.
#ifdef __SANITIZE_ADDRESS__
  // Not under AddressSanitizer (hironx-sim built with it too): its quarantine keeps freed memory
  // and resident memory tells nothing there; that run is for its overflow and use-after-free checks.
  std::cout << "fuzz: resident memory not bounded under AddressSanitizer\n";
#else
  EXPECT_LT(rss_end, rss_start + 64 * 1024);
#endif
}

}  // namespace
}  // namespace cellplan::execution
