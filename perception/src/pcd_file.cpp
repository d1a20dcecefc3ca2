#include "pcd_file.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <string_view>
#include <vector>

#include "frame_limits.h"
#include "geometry/errors.h"
#include "geometry/file_io.h"
#include "geometry/input_checks.h"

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
  std::size_t offset = 0;  // bytes into a binary point
  std::size_t bytes() const { return static_cast<std::size_t>(size) * static_cast<std::size_t>(count); }
};

enum class PcdData { Ascii, Binary, BinaryCompressed };

struct PcdHeader {
  std::vector<PcdField> fields;
  std::size_t point_bytes = 0;
  long width = 0;
  long height = 0;
  PcdViewpoint viewpoint;
  PcdData data = PcdData::Ascii;
  std::uint32_t compressed_bytes = 0;  // binary_compressed: the LZF data after the two sizes
  std::size_t points() const { return static_cast<std::size_t>(width) * static_cast<std::size_t>(height); }
  // The first field of that name; nullptr when there is none.
  const PcdField* field(const std::string& name) const {
    const auto it = std::find_if(fields.begin(), fields.end(), [&](const PcdField& f) { return f.name == name; });
    return it == fields.end() ? nullptr : &*it;
  }
};

long integerOf(const std::string& text, const std::string& what, long lo, long hi) {
  try {
    std::size_t used = 0;
    const long long v = std::stoll(text, &used);
    if (used == text.size() && v >= lo && v <= hi) return static_cast<long>(v);
  } catch (const std::exception&) {
  }
  throw InputError(what + ": '" + text + "' is not a whole number in [" + std::to_string(lo) + ", " +
                   std::to_string(hi) + "]");
}

// The decimal number (nan and inf too) that is all of [begin, end), a word of a line that a blank
// or the line's end follows; nullopt for anything else. strtod's hexadecimal floats are no PCD
// number: PCL's reader read "0x1p3" as 8 in the data but as 0 in the header.
std::optional<double> decimalOf(const char* begin, const char* end) {
  if (std::find_if(begin, end, [](char c) { return c == 'x' || c == 'X'; }) != end) return std::nullopt;
  char* parsed = nullptr;
  const double v = std::strtod(begin, &parsed);
  if (parsed != end || begin == end) return std::nullopt;
  return v;
}

double numberOf(const std::string& text, const std::string& what) {
  const std::optional<double> v = decimalOf(text.data(), text.data() + text.size());
  if (!v || !std::isfinite(*v)) throw InputError(what + ": '" + text + "' is not a finite number");
  return *v;
}

std::vector<std::string> wordsOf(const std::string& line) {
  std::istringstream s(line);
  std::vector<std::string> words;
  for (std::string w; s >> w;) words.push_back(w);
  return words;
}

constexpr std::array<std::string_view, 10> kHeaderKeys{"VERSION", "FIELDS", "SIZE",      "TYPE",   "COUNT",
                                                       "WIDTH",   "HEIGHT", "VIEWPOINT", "POINTS", "DATA"};

bool isHeaderKey(const std::string& word) {
  return std::find(kHeaderKeys.begin(), kHeaderKeys.end(), word) != kHeaderKeys.end();
}

// The data must not start with a header line or PCL's first comment ("# .PCD v0.7 - Point Cloud
// Data file format"): a header written twice would be read as data (PCL's reader parsed such lines
// as more header, and read the file otherwise). Peeks at the first bytes without moving `in`.
void checkNoHeaderAfterData(std::istream& in, const std::string& where) {
  const std::streampos data = in.tellg();
  char head[16] = {};
  in.read(head, sizeof head - 1);
  in.clear();
  in.seekg(data);
  const std::string first_line(head, std::strcspn(head, "\n"));
  std::istringstream words(first_line);
  std::string word;
  if (first_line.starts_with("# .PCD"))
    word = "# .PCD";
  else if (!(words >> word) || !isHeaderKey(word))
    return;
  throw InputError(where + ": a header line (" + word + ") after DATA: a header written twice, or corrupt");
}

// The header's lines up to DATA, by key; leaves `in` at the first byte of the data.
std::map<std::string, std::vector<std::string>> headerLines(std::istream& in, const std::string& where) {
  std::map<std::string, std::vector<std::string>> header;
  std::string line;
  std::size_t header_bytes = 0;
  while (!header.count("DATA")) {
    if (!std::getline(in, line)) throw InputError(where + ": not a PCD file (no DATA line in its header)");
    header_bytes += line.size() + 1;
    if (header_bytes > kMaxPcdHeaderBytes)
      throw InputError(where + ": not a PCD file (no DATA line in its first 64 KiB)");
    // A header is printable ASCII: what it says can then be quoted in a message as it is.
    if (std::any_of(line.begin(), line.end(), [](char c) { return (c < 0x20 && c != '\t' && c != '\r') || c >= 0x7f; }))
      throw InputError(where + ": not a PCD file (binary bytes in its header)");
    std::vector<std::string> words = wordsOf(line);
    if (words.empty() || words[0][0] == '#') continue;
    const std::string key = words[0];
    if (!isHeaderKey(key)) throw InputError(where + ": not a PCD file ('" + key.substr(0, 40) + "' in its header)");
    if (header.count(key)) throw InputError(where + ": " + key + " given twice in the header");
    words.erase(words.begin());
    if (key == "DATA" && words.size() != 1)
      throw InputError(where + ": DATA must be ascii, binary or binary_compressed");
    header[key] = std::move(words);
  }
  for (const char* key : {"FIELDS", "SIZE", "TYPE", "WIDTH", "HEIGHT", "POINTS"})
    if (!header.count(key)) throw InputError(where + ": the PCD header has no " + key);
  checkNoHeaderAfterData(in, where);
  return header;
}

// FIELDS, SIZE, TYPE and COUNT: the fields of a point, x, y and z among them.
std::vector<PcdField> fieldsOf(std::map<std::string, std::vector<std::string>>& header, const std::string& where) {
  const auto& names = header["FIELDS"];
  if (names.empty() || names.size() > 256) throw InputError(where + ": FIELDS must name 1 to 256 fields");
  const auto& sizes = header["SIZE"];
  const auto& types = header["TYPE"];
  const std::vector<std::string> counts =
      header.count("COUNT") ? header["COUNT"] : std::vector<std::string>(names.size(), "1");
  if (sizes.size() != names.size() || types.size() != names.size() || counts.size() != names.size())
    throw InputError(where + ": FIELDS names " + std::to_string(names.size()) +
                     " fields but SIZE, TYPE or COUNT gives " + std::to_string(sizes.size()) + ", " +
                     std::to_string(types.size()) + ", " + std::to_string(counts.size()));
  std::vector<PcdField> fields;
  std::size_t point_bytes = 0;
  for (std::size_t i = 0; i < names.size(); ++i) {
    PcdField f{names[i], static_cast<int>(integerOf(sizes[i], where + ": SIZE of " + names[i], 1, 8)),
               types[i].size() == 1 ? types[i][0] : '?',
               integerOf(counts[i], where + ": COUNT of " + names[i], 1, 1 << 20), point_bytes};
    const bool known = (f.type == 'F' && (f.size == 4 || f.size == 8)) ||
                       ((f.type == 'I' || f.type == 'U') && (f.size == 1 || f.size == 2 || f.size == 4 || f.size == 8));
    if (!known)
      throw InputError(where + ": field " + f.name + ": TYPE " + types[i] + " SIZE " + sizes[i] + " is not a PCD type");
    point_bytes += f.bytes();
    fields.push_back(f);
  }
  if (point_bytes > (1u << 20)) throw InputError(where + ": a point of " + std::to_string(point_bytes) + " bytes");
  for (const char* axis : {"x", "y", "z"}) {
    const auto it = std::find_if(fields.begin(), fields.end(), [&](const PcdField& f) { return f.name == axis; });
    if (it == fields.end()) throw InputError(where + ": has no x, y, z fields");
    if (it->type != 'F' || it->size != 4 || it->count != 1) throw InputError(where + ": x, y, z must be 32-bit floats");
  }
  return fields;
}

PcdViewpoint viewpointOf(const std::vector<std::string>& v, const std::string& where) {
  if (v.size() != 7) throw InputError(where + ": VIEWPOINT needs 7 numbers (tx ty tz qw qx qy qz)");
  double x[7];
  for (int i = 0; i < 7; ++i) x[i] = numberOf(v[i], where + ": VIEWPOINT");
  PcdViewpoint viewpoint;
  viewpoint.origin = {x[0], x[1], x[2]};
  if (viewpoint.origin.cwiseAbs().maxCoeff() > geometry::kCellScale)
    throw InputError(where + ": VIEWPOINT: the origin is more than 100 m away");
  viewpoint.orientation = Eigen::Quaterniond(x[3], x[4], x[5], x[6]);
  // Same tolerance as a dataset's poses (poseFromQuaternion): further off is a corrupt header.
  if (std::abs(viewpoint.orientation.norm() - 1.0) > 1e-3)
    throw InputError(where + ": VIEWPOINT: the quaternion's norm is " + std::to_string(viewpoint.orientation.norm()) +
                     ", not 1");
  viewpoint.orientation.normalize();
  return viewpoint;
}

// The lengths binary and binary_compressed data must have in `body` bytes after the header;
// `in` is left at the compressed bytes. (Ascii data are checked line by line as they are read.)
void checkDataLength(std::istream& in, std::uintmax_t body, PcdHeader& h, const std::string& where) {
  const std::uintmax_t raw = static_cast<std::uintmax_t>(h.points()) * h.point_bytes;
  if (h.data == PcdData::Binary) {
    if (body < raw)
      throw InputError(where + ": " + std::to_string(body) + " bytes of binary data, the header says " +
                       std::to_string(raw));
  } else if (h.data == PcdData::BinaryCompressed) {
    unsigned char sizes_le[8];
    if (!in.read(reinterpret_cast<char*>(sizes_le), 8))
      throw InputError(where + ": binary_compressed data without its sizes");
    std::uint32_t compressed = 0, uncompressed = 0;
    std::memcpy(&compressed, sizes_le, 4);  // PCD writes them little-endian, as this machine is
    std::memcpy(&uncompressed, sizes_le + 4, 4);
    if (uncompressed != raw)
      throw InputError(where + ": binary_compressed: " + std::to_string(uncompressed) +
                       " bytes uncompressed, the header says " + std::to_string(raw));
    // LZF packs at most 264 bytes into 3 (~88:1): a larger claim is a corrupt header, or a bomb.
    if (compressed == 0 || compressed > body - 8 || uncompressed / 100 > compressed)
      throw InputError(where + ": binary_compressed: " + std::to_string(compressed) + " compressed bytes for " +
                       std::to_string(uncompressed) + ", in a file with " + std::to_string(body - 8));
    h.compressed_bytes = compressed;
  }
}

// The header checked against itself and the file's length; leaves `in` at the data (after the
// two sizes of binary_compressed data).
PcdHeader readHeader(std::istream& in, std::uintmax_t file_bytes, const std::string& where) {
  auto header = headerLines(in, where);
  PcdHeader h;
  h.fields = fieldsOf(header, where);
  h.point_bytes = h.fields.back().offset + h.fields.back().bytes();
  const auto single = [&](const char* key) -> const std::string& {
    if (header[key].size() != 1) throw InputError(where + ": " + key + " needs one number");
    return header[key][0];
  };
  const long cap = static_cast<long>(kMaxCloudPoints);
  h.width = integerOf(single("WIDTH"), where + ": WIDTH", 1, cap);
  h.height = integerOf(single("HEIGHT"), where + ": HEIGHT", 1, cap);
  if (h.width * h.height > cap)
    throw InputError(where + ": WIDTH x HEIGHT = " + std::to_string(h.width * h.height) + " points, more than " +
                     std::to_string(kMaxCloudPoints));
  const long points = integerOf(single("POINTS"), where + ": POINTS", 0, cap);
  if (points != h.width * h.height)
    throw InputError(where + ": POINTS " + std::to_string(points) +
                     " is not WIDTH x HEIGHT = " + std::to_string(h.width * h.height));
  if (header.count("VIEWPOINT")) h.viewpoint = viewpointOf(header["VIEWPOINT"], where);

  const std::string& data = header["DATA"][0];
  if (data == "ascii")
    h.data = PcdData::Ascii;
  else if (data == "binary")
    h.data = PcdData::Binary;
  else if (data == "binary_compressed")
    h.data = PcdData::BinaryCompressed;
  else
    throw InputError(where + ": DATA '" + data.substr(0, 40) + "' is not ascii, binary or binary_compressed");
  const std::uintmax_t body =
      file_bytes - std::min<std::uintmax_t>(file_bytes, static_cast<std::uintmax_t>(in.tellg()));
  checkDataLength(in, body, h, where);
  return h;
}

// Where field f's value of point i is in decoded data: binary data hold point after point
// (`by_field` false), decompressed binary_compressed data field after field.
struct PointBytes {
  std::vector<std::uint8_t> bytes;
  bool by_field = false;
  const std::uint8_t* at(const PcdHeader& h, std::size_t i, const PcdField& f) const {
    return by_field ? bytes.data() + f.offset * h.points() + i * f.bytes()
                    : bytes.data() + i * h.point_bytes + f.offset;
  }
};

// `v` as a value of type T holds it: floats rounded (beyond their range to an infinity),
// integers truncated towards zero and clamped to T's range, NaN as 0.
template <typename T>
T convertedTo(double v) {
  if constexpr (std::is_floating_point_v<T>) {
    return static_cast<T>(v);
  } else {
    if (std::isnan(v)) return 0;
    // 2^digits is exact in a double, and the first value past T's largest.
    const double past_max = std::ldexp(1.0, std::numeric_limits<T>::digits);
    if (v >= past_max) return std::numeric_limits<T>::max();
    if (v <= static_cast<double>(std::numeric_limits<T>::lowest())) return std::numeric_limits<T>::lowest();
    return static_cast<T>(v);
  }
}

template <typename T>
void store(double v, std::uint8_t* at) {
  const T value = convertedTo<T>(v);
  std::memcpy(at, &value, sizeof value);
}

// An ascii value stored as its field's binary value.
void storeValue(double v, const PcdField& f, std::uint8_t* at) {
  if (f.type == 'F') return f.size == 4 ? store<float>(v, at) : store<double>(v, at);
  const bool is_signed = f.type == 'I';
  switch (f.size) {  // fieldsOf let through 1, 2, 4 and 8 only
    case 1:
      return is_signed ? store<std::int8_t>(v, at) : store<std::uint8_t>(v, at);
    case 2:
      return is_signed ? store<std::int16_t>(v, at) : store<std::uint16_t>(v, at);
    case 4:
      return is_signed ? store<std::int32_t>(v, at) : store<std::uint32_t>(v, at);
    default:
      return is_signed ? store<std::int64_t>(v, at) : store<std::uint64_t>(v, at);
  }
}

// What separates the values of an ascii line, as for PCL's reader (a vertical tab or a form feed
// is part of a word, which is then no number).
bool isBlank(char c) { return c == ' ' || c == '\t' || c == '\r'; }

// The numbers of one ascii line (none for a line of blanks); throws naming the point and the word
// that is not a number.
void numbersOf(const std::string& line, std::size_t point, std::vector<double>& numbers, const std::string& where) {
  numbers.clear();
  const char* p = line.c_str();
  const char* const end = p + line.size();
  for (;;) {
    while (p < end && isBlank(*p)) ++p;
    if (p == end) return;
    const char* word_end = p;
    while (word_end < end && !isBlank(*word_end)) ++word_end;
    const std::optional<double> v = decimalOf(p, word_end);
    if (!v)
      throw InputError(where + ": point " + std::to_string(point) + ": '" +
                       geometry::printable(std::string_view(p, static_cast<std::size_t>(word_end - p)), 40) +
                       "' is not a number");
    numbers.push_back(*v);
    p = word_end;
  }
}

// Ascii data, a line per point, as binary data.
PointBytes asciiPoints(std::istream& in, const PcdHeader& h, const std::string& where) {
  // Value k of a line is at byte value_at[k] of its point.
  std::vector<std::pair<const PcdField*, std::size_t>> value_at;
  for (const PcdField& f : h.fields)
    for (long c = 0; c < f.count; ++c) value_at.emplace_back(&f, f.offset + static_cast<std::size_t>(c) * f.size);
  PointBytes decoded;
  std::vector<double> numbers;
  std::string line;
  std::size_t point = 0;
  // Grown point by point, not sized from the header up front: a header's claim of 50 M points
  // costs nothing until the lines are there.
  while (point < h.points() && std::getline(in, line)) {
    numbersOf(line, point, numbers, where);
    if (numbers.empty()) continue;
    if (numbers.size() != value_at.size())
      throw InputError(where + ": point " + std::to_string(point) + " has " + std::to_string(numbers.size()) +
                       " values, the header says " + std::to_string(value_at.size()));
    decoded.bytes.resize((point + 1) * h.point_bytes);
    std::uint8_t* at = decoded.bytes.data() + point * h.point_bytes;
    for (std::size_t k = 0; k < numbers.size(); ++k)
      storeValue(numbers[k], *value_at[k].first, at + value_at[k].second);
    ++point;
  }
  if (point < h.points())
    throw InputError(where + ": " + std::to_string(point) + " points of data, the header says " +
                     std::to_string(h.points()));
  return decoded;
}

PointBytes binaryPoints(std::istream& in, const PcdHeader& h, const std::string& where) {
  PointBytes decoded;
  decoded.bytes.resize(h.points() * h.point_bytes);
  if (!in.read(reinterpret_cast<char*>(decoded.bytes.data()), static_cast<std::streamsize>(decoded.bytes.size())))
    throw InputError(where + ": cannot read its binary data");
  return decoded;
}

// LZF (liblzf's format, which PCL writes): a control byte c, then for c < 32 a run of c + 1
// literal bytes; otherwise a copy of length (c >> 5) + 2 (a 7 there adds the next byte to it)
// from ((c & 31) << 8) + the next byte + 1 bytes back in the output. Throws unless the input fills
// `out` exactly.
void lzfDecompress(const std::vector<std::uint8_t>& in, std::vector<std::uint8_t>& out, const std::string& where) {
  const auto corrupt = [&](std::size_t at, const char* why) {
    return InputError(where + ": binary_compressed: the compressed data are corrupt at byte " + std::to_string(at) +
                      " (" + why + ")");
  };
  std::size_t ip = 0, op = 0;
  while (ip < in.size()) {
    const std::size_t control_at = ip;
    const unsigned control = in[ip++];
    if (control < 32) {
      const std::size_t run = control + 1;
      if (ip + run > in.size()) throw corrupt(control_at, "a literal run past the end of the data");
      if (op + run > out.size()) throw corrupt(control_at, "more data than the header says");
      std::memcpy(out.data() + op, in.data() + ip, run);
      ip += run;
      op += run;
    } else {
      std::size_t length = control >> 5;
      if (length == 7) {
        if (ip >= in.size()) throw corrupt(control_at, "a copy's length past the end of the data");
        length += in[ip++];
      }
      if (ip >= in.size()) throw corrupt(control_at, "a copy's distance past the end of the data");
      const std::size_t back = ((control & 31u) << 8) + in[ip++] + 1;
      length += 2;
      if (back > op) throw corrupt(control_at, "a copy from before the start");
      if (op + length > out.size()) throw corrupt(control_at, "more data than the header says");
      if (back >= length) {
        std::memcpy(out.data() + op, out.data() + op - back, length);
        op += length;
      } else {  // byte by byte: a copy longer than its distance repeats what it has just written
        for (std::size_t k = 0; k < length; ++k, ++op) out[op] = out[op - back];
      }
    }
  }
  if (op != out.size())
    throw InputError(where + ": binary_compressed: the compressed data give " + std::to_string(op) +
                     " bytes, the header says " + std::to_string(out.size()));
}

PointBytes compressedPoints(std::istream& in, const PcdHeader& h, const std::string& where) {
  std::vector<std::uint8_t> compressed(h.compressed_bytes);
  if (!in.read(reinterpret_cast<char*>(compressed.data()), static_cast<std::streamsize>(compressed.size())))
    throw InputError(where + ": cannot read its binary_compressed data");
  PointBytes decoded;
  decoded.by_field = true;
  decoded.bytes.resize(h.points() * h.point_bytes);
  lzfDecompress(compressed, decoded.bytes, where);
  return decoded;
}

PointCloud cloudOf(const PcdHeader& h, const PointBytes& decoded) {
  const PcdField* fx = h.field("x");
  const PcdField* fy = h.field("y");
  const PcdField* fz = h.field("z");
  const PcdField* label = h.field("label");
  PointCloud cloud;
  cloud.width = static_cast<int>(h.width);
  cloud.height = static_cast<int>(h.height);
  cloud.points.resize(h.points());
  if (label) cloud.labels.resize(h.points());
  for (std::size_t i = 0; i < h.points(); ++i) {
    Eigen::Vector3f& p = cloud.points[i];
    std::memcpy(&p.x(), decoded.at(h, i, *fx), 4);
    std::memcpy(&p.y(), decoded.at(h, i, *fy), 4);
    std::memcpy(&p.z(), decoded.at(h, i, *fz), 4);
    if (label) std::memcpy(&cloud.labels[i], decoded.at(h, i, *label), std::min(4, label->size));
  }
  return cloud;
}

}  // namespace

bool PcdViewpoint::identity() const {
  return origin.isZero() && orientation.coeffs().isApprox(Eigen::Quaterniond::Identity().coeffs());
}

PcdFile readPcdFile(const fs::path& file) {
  const std::string where = file.string();
  geometry::checkInputFile(file, kMaxFrameFileBytes);
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(where + ": cannot be read");
  const PcdHeader h = readHeader(in, fs::file_size(file), where);
  const PointBytes decoded = h.data == PcdData::Ascii    ? asciiPoints(in, h, where)
                             : h.data == PcdData::Binary ? binaryPoints(in, h, where)
                                                         : compressedPoints(in, h, where);
  return {cloudOf(h, decoded), h.viewpoint};
}

}  // namespace cellplan::perception
