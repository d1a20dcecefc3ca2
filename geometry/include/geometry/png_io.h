#pragma once
// PNG files, on libpng: 16-bit grey read and written (depth maps in fixed units), 8-bit RGB and
// RGBA written (rendered colour frames, the report's pictures). Every module reads and writes its
// PNGs here. Sample values pass unchanged: no gamma, no sBIT shift, no palette or alpha expansion.

#include <cstdint>
#include <filesystem>
#include <functional>

#include "geometry/image.h"

namespace cellplan::geometry {

// What a PNG's header (IHDR) says, known before any pixel is decoded.
struct PngFormat {
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  int bit_depth = 0;    // bits per sample: 1, 2, 4, 8 or 16
  int colour_type = 0;  // the PNG specification's: 0 grey, 2 RGB, 3 palette, 4 grey + alpha, 6 RGBA
};

// Reads a 16-bit grey PNG. `check` sees the format first and throws to refuse it, in the caller's
// words: it must refuse a size the caller cannot hold (libpng's own limits are lifted for it; a
// header may claim 2^31 pixels a side). Throws InputError naming the file: "not a readable PNG
// (why)" when it has no PNG signature, is corrupt (libpng's reason; CRCs checked) or truncated
// (ends before its IEND chunk), and when `check` lets through a format other than 16-bit grey.
Image<std::uint16_t> readGrey16Png(const std::filesystem::path& file,
                                   const std::function<void(const PngFormat&)>& check);

// How hard zlib works. Fast: level 1, the Sub filter, run-length matches (OpenCV's default: a
// report's picture in ~6 ms). Smallest: level 9 and libpng's filter choice, ~20% smaller and ~20x
// slower (~0.25 s a 640x480 depth frame): for files that are committed, as the recorder's frames.
enum class PngCompression { Fast, Smallest };

// Written atomically (geometry::writeFileAtomically). Throws InputError naming the file when it
// cannot be written or the image is empty or its pixels do not fill width x height.
void writePng(const std::filesystem::path& file, const Image<std::uint16_t>& grey16,
              PngCompression compression = PngCompression::Fast);
void writePng(const std::filesystem::path& file, const Image<Rgb>& rgb,
              PngCompression compression = PngCompression::Fast);
void writePng(const std::filesystem::path& file, const Image<Rgba>& rgba,
              PngCompression compression = PngCompression::Fast);

}  // namespace cellplan::geometry
