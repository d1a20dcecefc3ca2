// A ROS 1 message's layout, read from its full definition text, to check a serialised message's
// lengths before roscpp deserialises it.
//
// Why: roscpp's deserialiser sizes each array to the count the bytes claim before it reads the
// elements, so a corrupt count (four bytes of a bag) makes it allocate and clear up to 32 GB
// before it finds the message too short: minutes of a stalled reader, or the process killed.
// The check walks the bytes with the layout and refuses a count the bytes left cannot hold.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace cellplan::perception::bag {

class MessageLayout {
 public:
  // `definition` is the full text gencpp keeps (ros::message_traits::definition): the message's
  // fields, then each message it uses after a line of '=' and "MSG: package/Type".
  MessageLayout(const std::string& type, const std::string& definition);

  // Empty when `bytes` are one whole message of this layout; otherwise why not (a string or array
  // longer than the bytes left, bytes left over).
  std::string check(const std::uint8_t* bytes, std::size_t size) const;

 private:
  struct Field {
    std::string type;  // a builtin ("float64", "string", "time") or a message "package/Type"
    std::string name;
    bool is_array = false;
    std::size_t fixed_count = 0;  // for type[N]; 0 with is_array for type[]
  };
  struct Walk;

  std::string type_;
  std::map<std::string, std::vector<Field>> messages_;
};

}  // namespace cellplan::perception::bag
