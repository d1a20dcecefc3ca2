#pragma once
// Images as plain values: row-major, pixel (u, v) = (column, row), the top row first. What the
// depth maps, rendered views and report pictures of every module are held in.

#include <cstddef>
#include <cstdint>
#include <vector>

namespace cellplan::geometry {

template <typename T>
struct Image {
  int width = 0;
  int height = 0;
  std::vector<T> pixels;

  Image() = default;
  Image(int w, int h, T fill = T{}) : width(w), height(h), pixels(static_cast<std::size_t>(w) * h, fill) {}
  T& at(int u, int v) { return pixels[static_cast<std::size_t>(v) * width + u]; }
  const T& at(int u, int v) const { return pixels[static_cast<std::size_t>(v) * width + u]; }
};

// 8-bit colour samples in file order (PNG's): an Image<Rgb> is its rows of interleaved R, G, B.
struct Rgb {
  std::uint8_t r = 0;
  std::uint8_t g = 0;
  std::uint8_t b = 0;
  bool operator==(const Rgb&) const = default;
};
struct Rgba {
  std::uint8_t r = 0;
  std::uint8_t g = 0;
  std::uint8_t b = 0;
  std::uint8_t a = 255;
  bool operator==(const Rgba&) const = default;
};
static_assert(sizeof(Rgb) == 3 && sizeof(Rgba) == 4, "pixels are handed to the PNG coder as packed samples");

}  // namespace cellplan::geometry
