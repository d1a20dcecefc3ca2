#pragma once
// Voxel keys of a cubic grid and an open-addressing table from key to a dense slot: the voxel grid
// is the hot loop of fusion, and a node-based map spends its time allocating.
#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <vector>

namespace cellplan::perception {

// The keys of the voxels of a cubic grid of edge `leaf` whose faces lie at whole multiples of it.
// 21 bits a coordinate: +-5 km at 5 mm, far beyond any cell.
class VoxelKeys {
 public:
  explicit VoxelKeys(float leaf) : inv_(1.0f / leaf) {}

  std::uint64_t keyOf(const Eigen::Vector3f& p) const { return pack(cell(p.x()), cell(p.y()), cell(p.z())); }
  // A key's coordinates as it holds them: x, y, z, each biased by 2^20 so that all are >= 0.
  static Eigen::Array3i fieldsOf(std::uint64_t key) {
    return {static_cast<int>(key & kMask), static_cast<int>(key >> 21 & kMask), static_cast<int>(key >> 42 & kMask)};
  }
  // The key of the voxel `dx, dy, dz` voxels away from `key`'s.
  static std::uint64_t offset(std::uint64_t key, int dx, int dy, int dz) {
    const Eigen::Array3i f = fieldsOf(key);
    return pack(std::int64_t{f.x()} + dx, std::int64_t{f.y()} + dy, std::int64_t{f.z()} + dz);
  }
  // A key's voxel x (from the grid's origin), and its row: the key of the voxel at x = 0 with the
  // same y and z. Keys ordered as integers are ordered by (z, y, x).
  static int xOf(std::uint64_t key) { return static_cast<int>(key & kMask) - (1 << 20); }
  static std::uint64_t rowOf(std::uint64_t key) { return (key & ~kMask) | (std::uint64_t{1} << 20); }
  // The key of the voxel at the grid's origin. Keys differ by the same amount for the same offset
  // between voxels anywhere in reach of a cell (no coordinate nears its 21 bits' ends).
  static std::uint64_t origin() { return pack(1 << 20, 1 << 20, 1 << 20); }

 private:
  static constexpr std::uint64_t kMask = 0x1FFFFF;

  std::int64_t cell(float x) const { return static_cast<std::int64_t>(std::floor(x * inv_)) + (1 << 20); }
  static std::uint64_t pack(std::int64_t x, std::int64_t y, std::int64_t z) {
    return (static_cast<std::uint64_t>(x) & kMask) | (static_cast<std::uint64_t>(y) & kMask) << 21 |
           (static_cast<std::uint64_t>(z) & kMask) << 42;
  }

  float inv_;
};

// An open-addressing table from voxel key to a dense slot (0, 1, 2 ... in the order of insertion).
class VoxelHash {
 public:
  static constexpr std::uint32_t kAbsent = ~std::uint32_t{0};

  explicit VoxelHash(std::size_t expected) {
    while (capacity_ < 2 * expected) capacity_ <<= 1;  // at most half full
    keys_.assign(capacity_, kEmpty);
    slots_.assign(capacity_, 0);
  }

  // The slot of `key`, a new one (the count so far) when it was absent.
  std::uint32_t insert(std::uint64_t key) {
    std::size_t h = find(key);
    if (keys_[h] == kEmpty) {
      if (2 * (size_ + 1) > capacity_) {
        grow();
        h = find(key);
      }
      keys_[h] = key;
      slots_[h] = static_cast<std::uint32_t>(size_++);
    }
    return slots_[h];
  }
  std::uint32_t slot(std::uint64_t key) const {
    const std::size_t h = find(key);
    return keys_[h] == kEmpty ? kAbsent : slots_[h];
  }
  std::size_t size() const { return size_; }

 private:
  static constexpr std::uint64_t kEmpty = ~std::uint64_t{0};
  std::size_t find(std::uint64_t key) const {
    const std::size_t mask = capacity_ - 1;
    std::size_t h = static_cast<std::size_t>((key * 0x9E3779B97F4A7C15ull) >> 20) & mask;
    while (keys_[h] != kEmpty && keys_[h] != key) h = (h + 1) & mask;
    return h;
  }
  void grow() {
    std::vector<std::uint64_t> old_keys = std::move(keys_);
    std::vector<std::uint32_t> old_slots = std::move(slots_);
    capacity_ <<= 1;
    keys_.assign(capacity_, kEmpty);
    slots_.assign(capacity_, 0);
    for (std::size_t i = 0; i < old_keys.size(); ++i)
      if (old_keys[i] != kEmpty) {
        const std::size_t h = find(old_keys[i]);
        keys_[h] = old_keys[i];
        slots_[h] = old_slots[i];
      }
  }

  std::size_t capacity_ = 1024;
  std::size_t size_ = 0;
  std::vector<std::uint64_t> keys_;
  std::vector<std::uint32_t> slots_;
};

}  // namespace cellplan::perception
