#include "frame_file_checks.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <vector>

#include "geometry/errors.h"
#include "geometry/file_io.h"
#include "geometry/input_checks.h"
#include "perception/camera.h"

namespace cellplan::perception {
namespace {

namespace fs = std::filesystem;
using geometry::InputError;

// Past this many bytes without DATA it is not a PCD header (PCL's own headers are ~200 bytes).
constexpr std::size_t kMaxPcdHeaderBytes = 64 * 1024;

struct PcdField {
  std::string name;
  int size = 0;
  char type = 0;
  long count = 1;
};

long integerOf(const std::string& text, const std::string& what, long lo, long hi) {
  try {
    std::size_t used = 0;
    const long long v = std::stoll(text, &used);
    if (used == text.size() && v >= lo && v <= hi) return static_cast<long>(v);
  } catch (const std::exception&) {
  }
  throw InputError(what + ": '" + text + "' is not a whole number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
}

double numberOf(const std::string& text, const std::string& what) {
  try {
    std::size_t used = 0;
    const double v = std::stod(text, &used);
    if (used == text.size() && std::isfinite(v)) return v;
  } catch (const std::exception&) {
  }
  throw InputError(what + ": '" + text + "' is not a finite number");
}

std::vector<std::string> wordsOf(const std::string& line) {
  std::istringstream s(line);
  std::vector<std::string> words;
  for (std::string w; s >> w;) words.push_back(w);
  return words;
}

// The ascii body: at least `points` lines, each with `values` numbers (PCL reads the first
// `points` lines and trusts their length).
void checkAsciiBody(std::istream& in, std::size_t points, std::size_t values, const std::string& where) {
  std::string line;
  std::size_t n = 0;
  while (n < points && std::getline(in, line)) {
    const auto start = line.find_first_not_of(" \t\r");
    if (start == std::string::npos) continue;
    std::istringstream s(line);
    std::size_t count = 0;
    for (std::string w; s >> w;) {
      char* end = nullptr;
      std::strtod(w.c_str(), &end);
      if (end == w.c_str() || *end != '\0')
        throw InputError(where + ": point " + std::to_string(n) + ": '" + geometry::printable(w, 40) + "' is not a number");
      ++count;
    }
    if (count != values)
      throw InputError(where + ": point " + std::to_string(n) + " has " + std::to_string(count) + " values, the header says " +
                       std::to_string(values));
    ++n;
  }
  if (n < points)
    throw InputError(where + ": " + std::to_string(n) + " points of data, the header says " + std::to_string(points));
}

}  // namespace

bool PcdViewpoint::identity() const {
  return origin.isZero() && orientation.coeffs().isApprox(Eigen::Quaterniond::Identity().coeffs());
}

PcdViewpoint checkPcdFile(const fs::path& file) {
  const std::string where = file.string();
  geometry::checkInputFile(file, kMaxFrameFileBytes);
  const std::uintmax_t file_bytes = fs::file_size(file);
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(where + ": cannot be read");

  std::map<std::string, std::vector<std::string>> header;
  std::string line;
  std::string data;
  std::size_t header_bytes = 0;
  while (data.empty()) {
    if (!std::getline(in, line)) throw InputError(where + ": not a PCD file (no DATA line in its header)");
    header_bytes += line.size() + 1;
    if (header_bytes > kMaxPcdHeaderBytes) throw InputError(where + ": not a PCD file (no DATA line in its first 64 KiB)");
    // A header is printable ASCII: what it says can then be quoted in a message as it is.
    if (std::any_of(line.begin(), line.end(), [](char c) { return (c < 0x20 && c != '\t' && c != '\r') || c >= 0x7f; }))
      throw InputError(where + ": not a PCD file (binary bytes in its header)");
    std::vector<std::string> words = wordsOf(line);
    if (words.empty() || words[0][0] == '#') continue;
    const std::string key = words[0];
    static const std::array<const char*, 10> kKeys{"VERSION", "FIELDS", "SIZE",      "TYPE",   "COUNT",
                                                   "WIDTH",   "HEIGHT", "VIEWPOINT", "POINTS", "DATA"};
    if (std::find(kKeys.begin(), kKeys.end(), key) == kKeys.end())
      throw InputError(where + ": not a PCD file ('" + key.substr(0, 40) + "' in its header)");
    if (header.count(key)) throw InputError(where + ": " + key + " given twice in the header");
    words.erase(words.begin());
    if (key == "DATA") {
      if (words.size() != 1) throw InputError(where + ": DATA must be ascii, binary or binary_compressed");
      data = words[0];
    }
    header[key] = std::move(words);
  }
  for (const char* key : {"FIELDS", "SIZE", "TYPE", "WIDTH", "HEIGHT", "POINTS"})
    if (!header.count(key)) throw InputError(where + ": the PCD header has no " + key);

  const auto& names = header["FIELDS"];
  if (names.empty() || names.size() > 256) throw InputError(where + ": FIELDS must name 1 to 256 fields");
  const auto& sizes = header["SIZE"];
  const auto& types = header["TYPE"];
  const std::vector<std::string> counts = header.count("COUNT") ? header["COUNT"] : std::vector<std::string>(names.size(), "1");
  if (sizes.size() != names.size() || types.size() != names.size() || counts.size() != names.size())
    throw InputError(where + ": FIELDS names " + std::to_string(names.size()) + " fields but SIZE, TYPE or COUNT gives " +
                     std::to_string(sizes.size()) + ", " + std::to_string(types.size()) + ", " + std::to_string(counts.size()));
  std::vector<PcdField> fields;
  std::size_t point_bytes = 0, values = 0;
  for (std::size_t i = 0; i < names.size(); ++i) {
    PcdField f{names[i], static_cast<int>(integerOf(sizes[i], where + ": SIZE of " + names[i], 1, 8)),
               types[i].size() == 1 ? types[i][0] : '?', integerOf(counts[i], where + ": COUNT of " + names[i], 1, 1 << 20)};
    const bool known = (f.type == 'F' && (f.size == 4 || f.size == 8)) ||
                       ((f.type == 'I' || f.type == 'U') && (f.size == 1 || f.size == 2 || f.size == 4 || f.size == 8));
    if (!known) throw InputError(where + ": field " + f.name + ": TYPE " + types[i] + " SIZE " + sizes[i] + " is not a PCD type");
    point_bytes += static_cast<std::size_t>(f.size) * f.count;
    values += f.count;
    fields.push_back(f);
  }
  if (point_bytes > (1u << 20)) throw InputError(where + ": a point of " + std::to_string(point_bytes) + " bytes");
  for (const char* axis : {"x", "y", "z"}) {
    const auto it = std::find_if(fields.begin(), fields.end(), [&](const PcdField& f) { return f.name == axis; });
    if (it == fields.end()) throw InputError(where + ": has no x, y, z fields");
    if (it->type != 'F' || it->size != 4 || it->count != 1) throw InputError(where + ": x, y, z must be 32-bit floats");
  }

  const auto single = [&](const char* key) -> const std::string& {
    if (header[key].size() != 1) throw InputError(where + ": " + key + " needs one number");
    return header[key][0];
  };
  const long cap = static_cast<long>(kMaxCloudPoints);
  const long width = integerOf(single("WIDTH"), where + ": WIDTH", 1, cap);
  const long height = integerOf(single("HEIGHT"), where + ": HEIGHT", 1, cap);
  if (width * height > cap)
    throw InputError(where + ": WIDTH x HEIGHT = " + std::to_string(width * height) + " points, more than " +
                     std::to_string(kMaxCloudPoints));
  const long points = integerOf(single("POINTS"), where + ": POINTS", 0, cap);
  if (points != width * height)
    throw InputError(where + ": POINTS " + std::to_string(points) + " is not WIDTH x HEIGHT = " + std::to_string(width * height));

  PcdViewpoint viewpoint;
  if (header.count("VIEWPOINT")) {
    const auto& v = header["VIEWPOINT"];
    if (v.size() != 7) throw InputError(where + ": VIEWPOINT needs 7 numbers (tx ty tz qw qx qy qz)");
    double x[7];
    for (int i = 0; i < 7; ++i) x[i] = numberOf(v[i], where + ": VIEWPOINT");
    viewpoint.origin = {x[0], x[1], x[2]};
    if (viewpoint.origin.cwiseAbs().maxCoeff() > geometry::kCellScale)
      throw InputError(where + ": VIEWPOINT: the origin is more than 100 m away");
    viewpoint.orientation = Eigen::Quaterniond(x[3], x[4], x[5], x[6]);
    // Same tolerance as a dataset's poses (poseFromQuaternion): further off is a corrupt header.
    if (std::abs(viewpoint.orientation.norm() - 1.0) > 1e-3)
      throw InputError(where + ": VIEWPOINT: the quaternion's norm is " + std::to_string(viewpoint.orientation.norm()) +
                       ", not 1");
    viewpoint.orientation.normalize();
  }

  const std::uintmax_t body = file_bytes - std::min<std::uintmax_t>(file_bytes, static_cast<std::uintmax_t>(in.tellg()));
  const std::uintmax_t raw = static_cast<std::uintmax_t>(points) * point_bytes;
  if (data == "ascii") {
    checkAsciiBody(in, static_cast<std::size_t>(points), values, where);
  } else if (data == "binary") {
    if (body < raw)
      throw InputError(where + ": " + std::to_string(body) + " bytes of binary data, the header says " + std::to_string(raw));
  } else if (data == "binary_compressed") {
    unsigned char sizes_le[8];
    if (!in.read(reinterpret_cast<char*>(sizes_le), 8)) throw InputError(where + ": binary_compressed data without its sizes");
    std::uint32_t compressed = 0, uncompressed = 0;
    std::memcpy(&compressed, sizes_le, 4);  // PCD writes them little-endian, as this machine is
    std::memcpy(&uncompressed, sizes_le + 4, 4);
    if (uncompressed != raw)
      throw InputError(where + ": binary_compressed: " + std::to_string(uncompressed) + " bytes uncompressed, the header says " +
                       std::to_string(raw));
    // LZF packs at most 264 bytes into 3 (~88:1): a larger claim is a corrupt header, or a bomb.
    if (compressed == 0 || compressed > body - 8 || uncompressed / 100 > compressed)
      throw InputError(where + ": binary_compressed: " + std::to_string(compressed) + " compressed bytes for " +
                       std::to_string(uncompressed) + ", in a file with " + std::to_string(body - 8));
  } else {
    throw InputError(where + ": DATA '" + data.substr(0, 40) + "' is not ascii, binary or binary_compressed");
  }
  return viewpoint;
}

void checkDepthPngFormat(const fs::path& file, const geometry::PngFormat& format) {
  const std::string where = file.string();
  const auto max_side = static_cast<std::uint32_t>(kMaxImageSide);
  if (format.width < 1 || format.height < 1 || format.width > max_side || format.height > max_side)
    throw InputError(where + ": " + std::to_string(format.width) + "x" + std::to_string(format.height) +
                     " pixels; a depth image has 1 to " + std::to_string(kMaxImageSide) + " a side");
  if (format.colour_type != 0)
    throw InputError(where + ": PNG colour type " + std::to_string(format.colour_type) +
                     "; a depth image is one channel of grey (colour type 0)");
  if (format.bit_depth != 16)
    throw InputError(where + ": " + std::to_string(format.bit_depth) +
                     "-bit depth; expected 16-bit unsigned depth (e.g. 5000 units per metre)");
}

}  // namespace cellplan::perception
