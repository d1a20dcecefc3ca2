#include "message_layout.h"

#include <cstring>
#include <optional>
#include <sstream>

namespace cellplan::perception::bag {
namespace {

// Sizes of ROS 1's fixed-size builtin types on the wire; string is the one of variable size.
std::optional<std::size_t> builtinSize(const std::string& type) {
  static const std::map<std::string, std::size_t> sizes{{"bool", 1},    {"int8", 1},    {"uint8", 1},   {"byte", 1},
                                                        {"char", 1},    {"int16", 2},   {"uint16", 2},  {"int32", 4},
                                                        {"uint32", 4},  {"float32", 4}, {"int64", 8},   {"uint64", 8},
                                                        {"float64", 8}, {"time", 8},    {"duration", 8}};
  const auto it = sizes.find(type);
  if (it == sizes.end()) return std::nullopt;
  return it->second;
}

std::string trimmed(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t\r") - b + 1);
}

// A field's type as a key of the layout: builtins as they are, a message type qualified with its
// package (genmsg's rule: Header is std_msgs/Header, a bare name is of the using message's package).
std::string qualified(const std::string& type, const std::string& package) {
  if (type == "string" || builtinSize(type) || type.find('/') != std::string::npos) return type;
  if (type == "Header") return "std_msgs/Header";
  return package + "/" + type;
}

}  // namespace

MessageLayout::MessageLayout(const std::string& type, const std::string& definition) : type_(type) {
  std::istringstream in(definition);
  std::string current = type, line;
  messages_[current];
  while (std::getline(in, line)) {
    line = trimmed(line.substr(0, line.find('#')));
    if (line.empty() || line.find_first_not_of('=') == std::string::npos) continue;
    if (line.rfind("MSG:", 0) == 0) {
      current = trimmed(line.substr(4));
      messages_[current];
      continue;
    }
    if (line.find('=') != std::string::npos) continue;  // a constant: not on the wire
    std::istringstream words(line);
    Field f;
    words >> f.type >> f.name;
    if (const auto open = f.type.find('['); open != std::string::npos) {
      f.is_array = true;
      const std::string count = f.type.substr(open + 1, f.type.size() - open - 2);
      f.fixed_count = count.empty() ? 0 : std::stoul(count);
      f.type.erase(open);
    }
    f.type = qualified(f.type, current.substr(0, current.find('/')));
    messages_[current].push_back(f);
  }
}

// The walk over one message's bytes: each step takes what its field needs from the bytes left,
// and the first step that cannot ends the walk with the reason.
struct MessageLayout::Walk {
  const MessageLayout& layout;
  const std::uint8_t* at;
  std::size_t left;
  std::string error;

  bool take(std::size_t n, const std::string& what) {
    if (n > left) {
      error = what + " needs " + std::to_string(n) + " bytes, " + std::to_string(left) + " are left";
      return false;
    }
    at += n;
    left -= n;
    return true;
  }

  bool count(std::uint32_t& n, const std::string& what) {
    const std::uint8_t* length = at;
    if (!take(4, what + "'s length")) return false;
    std::memcpy(&n, length, 4);  // ROS 1's wire is little-endian, as every host it runs on
    return true;
  }

  // The wire size of `type` when it has one size, so an array of it is checked at once.
  std::optional<std::size_t> fixedSize(const std::string& type) const {
    if (type == "string") return std::nullopt;
    if (const auto size = builtinSize(type)) return size;
    const auto it = layout.messages_.find(type);
    if (it == layout.messages_.end()) return std::nullopt;
    std::size_t total = 0;
    for (const Field& f : it->second) {
      if (f.is_array && f.fixed_count == 0) return std::nullopt;
      const auto one = fixedSize(f.type);
      if (!one) return std::nullopt;
      total += *one * (f.is_array ? f.fixed_count : 1);
    }
    return total;
  }

  bool value(const std::string& type, const std::string& what) {
    if (type == "string") {
      std::uint32_t n = 0;
      return count(n, what) && take(n, what);
    }
    if (const auto size = builtinSize(type)) return take(*size, what);
    const auto it = layout.messages_.find(type);
    if (it == layout.messages_.end()) {
      error = what + ": type " + type + " is not in the definition";
      return false;
    }
    for (const Field& f : it->second)
      if (!field(f, what + "." + f.name)) return false;
    return true;
  }

  bool field(const Field& f, const std::string& what) {
    if (!f.is_array) return value(f.type, what);
    std::uint32_t n = static_cast<std::uint32_t>(f.fixed_count);
    if (f.fixed_count == 0 && !count(n, what)) return false;
    if (const auto size = fixedSize(f.type)) {
      // In 64 bits: roscpp's own product is 32 bits and wraps.
      if (std::uint64_t(*size) * n > left || (*size == 0 && n > left)) {
        error = what + ": " + std::to_string(n) + " elements of " + std::to_string(*size) + " bytes, " +
                std::to_string(left) + " bytes are left";
        return false;
      }
      return take(*size * n, what);
    }
    // Elements of variable size take at least a length each, so the loop ends within the bytes.
    for (std::uint32_t i = 0; i < n; ++i)
      if (!value(f.type, what + "[" + std::to_string(i) + "]")) return false;
    return true;
  }
};

std::string MessageLayout::check(const std::uint8_t* bytes, std::size_t size) const {
  Walk walk{*this, bytes, size, {}};
  for (const Field& f : messages_.at(type_))
    if (!walk.field(f, f.name)) return walk.error;
  if (walk.left != 0) return "bytes left over after the message's last field: " + std::to_string(walk.left);
  return "";
}

}  // namespace cellplan::perception::bag
