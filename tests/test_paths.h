#pragma once
// Where the tests find the project's data and this build's programs. The paths are compiled into
// one generated source of the build folder (tests/CMakeLists.txt), not into every test as macros:
// an absolute path in a test's compile line made ccache miss it in every other clone.

#include <filesystem>
#include <string>

namespace cellplan::test {

std::filesystem::path datasetsDir();  // the project's datasets/
std::filesystem::path sharedDir();    // ../shared beside the clone (CI lays it there)
std::string cellplanProgram();        // this build's cellplan
std::string simulatorProgram();       // this build's hironx-sim
std::filesystem::path webDir();       // the page scripts bundled beside cellplan
std::filesystem::path outputDir();    // the tests' build folder, for output kept after a run

}  // namespace cellplan::test
