#pragma once
// Strong index types: a link id cannot be passed where a joint id is meant.

#include <cstddef>
#include <cstdint>
#include <functional>

namespace cellplan::geometry {

template <class Tag>
class Id {
 public:
  constexpr explicit Id(std::uint32_t value) : value_(value) {}
  constexpr std::uint32_t value() const { return value_; }
  constexpr std::size_t index() const { return value_; }
  friend constexpr bool operator==(Id a, Id b) { return a.value_ == b.value_; }
  friend constexpr bool operator!=(Id a, Id b) { return a.value_ != b.value_; }
  friend constexpr bool operator<(Id a, Id b) { return a.value_ < b.value_; }

 private:
  std::uint32_t value_;
};

using LinkId = Id<struct LinkTag>;
using JointId = Id<struct JointTag>;

}  // namespace cellplan::geometry

template <class Tag>
struct std::hash<cellplan::geometry::Id<Tag>> {
  std::size_t operator()(cellplan::geometry::Id<Tag> id) const noexcept { return id.value(); }
};
