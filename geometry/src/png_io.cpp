#include "geometry/png_io.h"

#include <png.h>
#include <zlib.h>

#include <bit>
#include <csetjmp>
#include <cstdio>
#include <fstream>
#include <new>
#include <string>
#include <vector>

#include "geometry/errors.h"
#include "geometry/file_io.h"

namespace cellplan::geometry {
namespace {

namespace fs = std::filesystem;

// libpng reports a failure through onError and must not get control back: the message is kept
// here and onError jumps to the setjmp in `guarded`. A fixed buffer, so that no C++ object is
// made inside libpng's frames.
struct PngErrors {
  char message[200] = "";
};

[[noreturn]] void onError(png_structp png, png_const_charp message) {
  auto* errors = static_cast<PngErrors*>(png_get_error_ptr(png));
  std::snprintf(errors->message, sizeof errors->message, "%s", message);
  png_longjmp(png, 1);
}

// Warnings (an odd colour profile, a damaged ancillary chunk libpng drops) leave the samples
// right: nothing to print.
void onWarning(png_structp, png_const_charp) {}

// Runs `step` (libpng calls); false when libpng failed in it. libpng leaves a failing call by a
// longjmp to here, which runs no destructor: `step` must make no C++ object that has one.
template <typename Step>
bool guarded(png_structp png, const Step& step) {
  if (setjmp(png_jmpbuf(png))) return false;
  step();
  return true;
}

// The 16-bit samples PNG stores big-endian as this machine's integers.
void nativeByteOrder(png_structp png) {
  if constexpr (std::endian::native == std::endian::little) png_set_swap(png);
}

enum class Direction { Read, Write };

// libpng's structures for coding one file, freed however the coding ends.
template <Direction kDirection>
class Coder {
 public:
  Coder() {
    png_ = kDirection == Direction::Read ? png_create_read_struct(PNG_LIBPNG_VER_STRING, &errors_, onError, onWarning)
                                         : png_create_write_struct(PNG_LIBPNG_VER_STRING, &errors_, onError, onWarning);
    if (png_) info_ = png_create_info_struct(png_);
    if (!info_) {
      destroy();
      throw std::bad_alloc();
    }
  }
  ~Coder() { destroy(); }
  Coder(const Coder&) = delete;
  Coder& operator=(const Coder&) = delete;
  png_structp png() const { return png_; }
  png_infop info() const { return info_; }
  const char* error() const { return errors_.message; }

 private:
  PngErrors errors_;
  png_structp png_ = nullptr;
  png_infop info_ = nullptr;
  void destroy() {
    if constexpr (kDirection == Direction::Read)
      png_destroy_read_struct(&png_, &info_, nullptr);
    else
      png_destroy_write_struct(&png_, &info_);
  }
};

// A short read is a truncated file: every chunk, IEND too, is read through here.
void readFromStream(png_structp png, png_bytep data, std::size_t length) {
  auto* in = static_cast<std::istream*>(png_get_io_ptr(png));
  if (!in->read(reinterpret_cast<char*>(data), static_cast<std::streamsize>(length)))
    png_error(png, "truncated: the file ends before its IEND chunk");
}

// Into memory: the file is then written whole, atomically.
void appendToString(png_structp png, png_bytep data, std::size_t length) {
  auto* bytes = static_cast<std::string*>(png_get_io_ptr(png));
  bool appended = true;
  try {
    bytes->append(reinterpret_cast<const char*>(data), length);
  } catch (const std::bad_alloc&) {
    appended = false;
  }
  // No exception may cross libpng's frames, and no jump may leave a handler: libpng's error after it.
  if (!appended) png_error(png, "out of memory");
}

void flushNothing(png_structp) {}

// How an Image's pixel type is stored in a PNG.
template <typename Pixel>
struct PngLayout;
template <>
struct PngLayout<std::uint16_t> {
  static constexpr int bit_depth = 16, colour_type = PNG_COLOR_TYPE_GRAY;
};
template <>
struct PngLayout<Rgb> {
  static constexpr int bit_depth = 8, colour_type = PNG_COLOR_TYPE_RGB;
};
template <>
struct PngLayout<Rgba> {
  static constexpr int bit_depth = 8, colour_type = PNG_COLOR_TYPE_RGB_ALPHA;
};

template <typename Pixel>
std::vector<png_bytep> rowPointers(Image<Pixel>& image) {
  std::vector<png_bytep> rows(static_cast<std::size_t>(image.height));
  for (int v = 0; v < image.height; ++v)
    rows[static_cast<std::size_t>(v)] = reinterpret_cast<png_bytep>(&image.at(0, v));
  return rows;
}

void setCompression(png_structp png, PngCompression compression) {
  if (compression == PngCompression::Smallest) {
    png_set_compression_level(png, Z_BEST_COMPRESSION);
  } else {
    png_set_compression_level(png, Z_BEST_SPEED);
    png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB);
    png_set_compression_strategy(png, Z_RLE);
  }
}

template <typename Pixel>
void write(const fs::path& file, const Image<Pixel>& image, PngCompression compression) {
  const std::string where = file.string();
  if (image.width < 1 || image.height < 1 ||
      image.pixels.size() != static_cast<std::size_t>(image.width) * image.height)
    throw InputError(where + ": cannot write PNG of " + std::to_string(image.width) + "x" +
                     std::to_string(image.height) + " pixels from " + std::to_string(image.pixels.size()));
  // libpng takes rows of non-const bytes but only reads them.
  std::vector<png_bytep> rows = rowPointers(const_cast<Image<Pixel>&>(image));
  std::string bytes;
  Coder<Direction::Write> encoder;
  png_structp png = encoder.png();
  png_infop info = encoder.info();
  const bool written = guarded(png, [&] {
    png_set_write_fn(png, &bytes, appendToString, flushNothing);
    setCompression(png, compression);
    png_set_IHDR(png, info, static_cast<png_uint_32>(image.width), static_cast<png_uint_32>(image.height),
                 PngLayout<Pixel>::bit_depth, PngLayout<Pixel>::colour_type, PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_write_info(png, info);
    if (PngLayout<Pixel>::bit_depth == 16) nativeByteOrder(png);
    png_write_image(png, rows.data());
    png_write_end(png, nullptr);
  });
  if (!written) throw InputError(where + ": cannot write PNG (" + encoder.error() + ")");
  writeFileAtomically(file, bytes);
}

}  // namespace

Image<std::uint16_t> readGrey16Png(const fs::path& file, const std::function<void(const PngFormat&)>& check) {
  const std::string where = file.string();
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(where + ": cannot be read");
  png_byte signature[8];
  if (!in.read(reinterpret_cast<char*>(signature), sizeof signature) ||
      png_sig_cmp(signature, 0, sizeof signature) != 0)
    throw InputError(where + ": not a readable PNG (no PNG signature)");

  Coder<Direction::Read> decoder;
  png_structp png = decoder.png();
  png_infop info = decoder.info();
  const auto unreadable = [&] { return InputError(where + ": not a readable PNG (" + decoder.error() + ")"); };
  const bool header_read = guarded(png, [&] {
    png_set_read_fn(png, &in, readFromStream);
    png_set_sig_bytes(png, sizeof signature);
    png_set_user_limits(png, PNG_UINT_31_MAX, PNG_UINT_31_MAX);  // `check` judges the size, in its words
    png_read_info(png, info);
  });
  if (!header_read) throw unreadable();
  const PngFormat format{png_get_image_width(png, info), png_get_image_height(png, info), png_get_bit_depth(png, info),
                         png_get_color_type(png, info)};
  check(format);
  if (format.bit_depth != 16 || format.colour_type != PNG_COLOR_TYPE_GRAY)
    throw InputError(where + ": a " + std::to_string(format.bit_depth) + "-bit PNG of colour type " +
                     std::to_string(format.colour_type) + ", not 16-bit grey");

  Image<std::uint16_t> image(static_cast<int>(format.width), static_cast<int>(format.height));
  std::vector<png_bytep> rows = rowPointers(image);
  const bool pixels_read = guarded(png, [&] {
    nativeByteOrder(png);
    png_set_interlace_handling(png);
    png_read_update_info(png, info);
    png_read_image(png, rows.data());
    png_read_end(png, nullptr);  // the chunks after the pixels, up to IEND: a truncated file ends in them
  });
  if (!pixels_read) throw unreadable();
  return image;
}

void writePng(const fs::path& file, const Image<std::uint16_t>& grey16, PngCompression compression) {
  write(file, grey16, compression);
}
void writePng(const fs::path& file, const Image<Rgb>& rgb, PngCompression compression) {
  write(file, rgb, compression);
}
void writePng(const fs::path& file, const Image<Rgba>& rgba, PngCompression compression) {
  write(file, rgba, compression);
}

}  // namespace cellplan::geometry
