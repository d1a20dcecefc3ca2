#pragma once
// hironx-sim started as a subprocess on a free loopback port, for tests and benchmarks.

#include <string>
#include <vector>

#include "execution/simulator_process.h"
#include "test_paths.h"

namespace cellplan::test {

// The test build's hironx-sim; killed when it goes out of scope.
class SimProcess : public execution::SimulatorProcess {
 public:
  explicit SimProcess(std::vector<std::string> args) : SimulatorProcess(simulatorProgram(), std::move(args)) {}
};

}  // namespace cellplan::test
