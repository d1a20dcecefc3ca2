#pragma once
// Every JSON text the console sends. Strings from outside (a request's path, a recording's file
// name) need not be UTF-8: their bad bytes go out as U+FFFD, where nlohmann's default throws
// (which, in the 404 handler for GET /%ff, aborted the console).
#include <nlohmann/json.hpp>
#include <string>

namespace cellplan::console {

inline std::string jsonText(const nlohmann::json& j) {
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace cellplan::console
