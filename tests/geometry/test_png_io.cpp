// PNG reading and writing (geometry/png_io.h) against OpenCV's codec, an independent one: what
// one writes the other reads sample for sample; and the files a depth reader must refuse.
#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "geometry/errors.h"
#include "geometry/file_io.h"
#include "geometry/png_io.h"

namespace cellplan::geometry {
namespace {

namespace fs = std::filesystem;

// Accepts every format: the tests of the format itself.
void anyFormat(const PngFormat&) {}

class PngFiles : public ::testing::Test {
 protected:
  fs::path dir = fs::temp_directory_path() / ("cellplan_png_" + std::to_string(::getpid()));
  fs::path file = dir / "image.png";
  void SetUp() override { fs::create_directories(dir); }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
  // The InputError reading `file` gives; "" when it reads.
  std::string readError(const std::function<void(const PngFormat&)>& check = anyFormat) {
    try {
      readGrey16Png(file, check);
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  }
};

// Odd sizes (rows not a multiple of anything) and every byte of a sample used.
Image<std::uint16_t> rampGrey16(int w, int h) {
  Image<std::uint16_t> image(w, h);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) image.at(u, v) = static_cast<std::uint16_t>((v * 7919 + u * 257) % 65536);
  image.at(0, 0) = 0;
  image.at(w - 1, h - 1) = 65535;
  return image;
}

TEST_F(PngFiles, Grey16RoundTripsAndOpenCvReadsTheSameSamples) {
  const Image<std::uint16_t> image = rampGrey16(37, 23);
  writePng(file, image);
  PngFormat seen;
  const Image<std::uint16_t> back = readGrey16Png(file, [&](const PngFormat& f) { seen = f; });
  EXPECT_EQ(seen.width, 37u);
  EXPECT_EQ(seen.height, 23u);
  EXPECT_EQ(seen.bit_depth, 16);
  EXPECT_EQ(seen.colour_type, 0);
  ASSERT_EQ(back.width, 37);
  ASSERT_EQ(back.height, 23);
  EXPECT_EQ(back.pixels, image.pixels);
  const cv::Mat cv = cv::imread(file.string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(cv.type(), CV_16UC1);
  for (int v = 0; v < 23; ++v)
    for (int u = 0; u < 37; ++u) ASSERT_EQ(cv.at<std::uint16_t>(v, u), image.at(u, v)) << u << ", " << v;
  // The other compression: other bytes, the same samples.
  writePng(file, image, PngCompression::Smallest);
  EXPECT_EQ(readGrey16Png(file, anyFormat).pixels, image.pixels);
}

TEST_F(PngFiles, ReadsWhatOpenCvWrites) {
  const Image<std::uint16_t> image = rampGrey16(64, 48);
  cv::Mat cv(48, 64, CV_16UC1);
  for (int v = 0; v < 48; ++v)
    for (int u = 0; u < 64; ++u) cv.at<std::uint16_t>(v, u) = image.at(u, v);
  ASSERT_TRUE(cv::imwrite(file.string(), cv));
  EXPECT_EQ(readGrey16Png(file, anyFormat).pixels, image.pixels);
}

TEST_F(PngFiles, RgbAndRgbaAsOpenCvReadsThem) {
  Image<Rgb> rgb(5, 3);
  Image<Rgba> rgba(5, 3);
  for (int v = 0; v < 3; ++v)
    for (int u = 0; u < 5; ++u) {
      const auto c = static_cast<std::uint8_t>(40 * u + v);
      rgb.at(u, v) = {c, static_cast<std::uint8_t>(255 - c), static_cast<std::uint8_t>(u * v)};
      rgba.at(u, v) = {c, static_cast<std::uint8_t>(255 - c), static_cast<std::uint8_t>(u * v),
                       static_cast<std::uint8_t>(50 * v)};
    }
  writePng(file, rgb);
  const cv::Mat bgr = cv::imread(file.string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(bgr.type(), CV_8UC3);
  const fs::path file_rgba = dir / "rgba.png";
  writePng(file_rgba, rgba);
  const cv::Mat bgra = cv::imread(file_rgba.string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(bgra.type(), CV_8UC4);
  for (int v = 0; v < 3; ++v)
    for (int u = 0; u < 5; ++u) {
      const Rgb& c = rgb.at(u, v);
      EXPECT_EQ(bgr.at<cv::Vec3b>(v, u), cv::Vec3b(c.b, c.g, c.r)) << u << ", " << v;
      const Rgba& d = rgba.at(u, v);
      EXPECT_EQ(bgra.at<cv::Vec4b>(v, u), cv::Vec4b(d.b, d.g, d.r, d.a)) << u << ", " << v;
    }
}

TEST_F(PngFiles, WritesAtomicallyAndRefusesImagesWithoutTheirPixels) {
  writePng(file, rampGrey16(4, 4));
  EXPECT_FALSE(fs::exists(file.string() + ".tmp"));
  Image<Rgb> short_of_pixels(4, 4);
  short_of_pixels.pixels.pop_back();
  EXPECT_THROW(writePng(file, short_of_pixels), InputError);
  EXPECT_THROW(writePng(file, Image<Rgb>()), InputError);
  EXPECT_THROW(writePng(dir / "no_folder/image.png", rampGrey16(4, 4)), InputError);
  EXPECT_EQ(readGrey16Png(file, anyFormat).pixels, rampGrey16(4, 4).pixels);  // the good file stayed
}

// PNG's chunk checksum (CRC-32, as zlib's), to forge a header that libpng takes as intact.
std::uint32_t crc32(std::string_view bytes) {
  std::uint32_t c = 0xffffffffu;
  for (const unsigned char b : bytes) {
    c ^= b;
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xedb88320u & (0u - (c & 1u)));
  }
  return c ^ 0xffffffffu;
}

TEST_F(PngFiles, CheckSeesTheFormatBeforeAnyPixel) {
  writePng(file, rampGrey16(300, 200));
  const auto tooWide = [](const PngFormat& f) {
    if (f.width > 256) throw InputError("too wide: " + std::to_string(f.width));
  };
  EXPECT_EQ(readError(tooWide), "too wide: 300");
  // A header claiming 1e6 x 1e6 pixels: the caller's limit speaks, not libpng's (1e6 a side).
  std::string png = readTextFile(file);
  const std::string huge("\x00\x0f\x42\x40\x00\x0f\x42\x40", 8);  // 1000000, big-endian, twice
  png.replace(16, 8, huge);
  const std::uint32_t crc = crc32(std::string_view(png).substr(12, 4 + 13));  // IHDR's type and data
  for (int k = 0; k < 4; ++k) png[29 + k] = static_cast<char>(crc >> (24 - 8 * k));
  std::ofstream(file, std::ios::binary | std::ios::trunc) << png;
  EXPECT_EQ(readError(tooWide), "too wide: 1000000");
}

TEST_F(PngFiles, RefusesWhatIsNotAReadable16BitGreyPng) {
  std::ofstream(file, std::ios::binary) << "not a PNG at all";
  EXPECT_NE(readError().find("image.png: not a readable PNG (no PNG signature)"), std::string::npos) << readError();

  writePng(file, rampGrey16(64, 48));
  const std::string good = readTextFile(file);
  std::ofstream(file, std::ios::binary | std::ios::trunc) << good.substr(0, good.size() / 2);
  EXPECT_NE(readError().find("not a readable PNG (truncated"), std::string::npos) << readError();
  std::ofstream(file, std::ios::binary | std::ios::trunc) << good.substr(0, good.size() - 6);  // inside IEND
  EXPECT_NE(readError().find("not a readable PNG (truncated"), std::string::npos) << readError();

  std::string spoilt = good;
  spoilt[spoilt.size() / 2] ^= 0x55;  // inside the pixel data: its CRC no longer matches
  std::ofstream(file, std::ios::binary | std::ios::trunc) << spoilt;
  EXPECT_NE(readError().find("not a readable PNG ("), std::string::npos) << readError();

  Image<Rgb> colour(8, 8);
  writePng(file, colour);
  EXPECT_NE(readError().find("a 8-bit PNG of colour type 2, not 16-bit grey"), std::string::npos) << readError();
  ASSERT_TRUE(cv::imwrite(file.string(), cv::Mat(8, 8, CV_8UC1, cv::Scalar(9))));
  EXPECT_NE(readError().find("a 8-bit PNG of colour type 0, not 16-bit grey"), std::string::npos) << readError();
  fs::remove(file);
  EXPECT_NE(readError().find("image.png: cannot be read"), std::string::npos) << readError();
}

}  // namespace
}  // namespace cellplan::geometry
