#pragma once
// Modules: parts of the program built as shared objects of their own and loaded with dlopen the
// first time a command needs them, so that the heavy libraries they link (PCL and OpenCV for
// perception, ROS 1 for the real cell's controller and bags) are loaded only by the commands that
// use them, and `cellplan --help`, `robot fk` or `plan` start without them.
//
// A module exports one C function, named by its interface, returning a table of its functions whose
// first member is `int version`. The table's header is included by both sides and carries no type of
// the heavy libraries.
#include <string>

namespace cellplan::geometry {

// The table the module at `path` returns from its exported function `entry`, loaded once per
// process (later calls return the same table). Throws std::runtime_error with the reason when the
// file cannot be loaded, lacks `entry`, or returns another version: an installation fault, not the
// user's input. A failed load is tried again on the next call.
const void* loadModuleTable(const std::string& path, const std::string& entry, int version);

template <typename Table>
const Table& loadModule(const std::string& path, const std::string& entry, int version) {
  return *static_cast<const Table*>(loadModuleTable(path, entry, version));
}

}  // namespace cellplan::geometry
