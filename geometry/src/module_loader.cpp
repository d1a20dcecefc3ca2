#include "geometry/module_loader.h"

#include <dlfcn.h>

#include <map>
#include <mutex>
#include <stdexcept>

namespace cellplan::geometry {

const void* loadModuleTable(const std::string& path, const std::string& entry, int version) {
  static std::mutex mutex;
  static std::map<std::string, const void*> loaded;  // path + entry -> table
  const std::lock_guard lock(mutex);
  const std::string key = path + '\n' + entry;
  if (const auto it = loaded.find(key); it != loaded.end()) return it->second;

  // RTLD_LOCAL: the module's copies of the heavy libraries' symbols stay its own. The handle is
  // never closed: the tables, and objects the module made, live as long as the process.
  void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) throw std::runtime_error("cannot load the module " + path + ": " + dlerror());
  const auto function = reinterpret_cast<const void* (*)()>(dlsym(handle, entry.c_str()));
  if (!function) throw std::runtime_error(path + ": no " + entry + " in the module");
  const void* table = function();
  // Every table starts with its version, so that a module left from another build is refused.
  if (!table || *static_cast<const int*>(table) != version)
    throw std::runtime_error(path + ": another version of the module (rebuild the project)");
  loaded.emplace(key, table);
  return table;
}

}  // namespace cellplan::geometry
