#include "bag_structure.h"

#include <bzlib.h>
#include <roslz4/lz4s.h>

#include <cstdint>
#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <vector>

#include "geometry/errors.h"

namespace cellplan::perception::bag {
namespace {

using geometry::InputError;

// The record kinds of bag format 2.0 (the "op" field of each record's header).
constexpr std::uint8_t kMessageData = 0x02, kBagHeader = 0x03, kIndexData = 0x04, kChunk = 0x05, kChunkInfo = 0x06,
                       kConnection = 0x07;
constexpr std::uint64_t kBagHeaderAt = 13;  // after "#ROSBAG V2.0\n"
// rosbag writes chunks of about 768 KB; a chunk claiming more than this uncompressed is corrupt
// (and would be allocated whole by rosbag_storage before anything is read).
constexpr std::uint64_t kLargestChunk = std::uint64_t(1) << 30;

// One record's header fields (name -> raw value bytes) and where its data lies.
struct Record {
  std::map<std::string, std::string> fields;
  std::uint64_t data_at = 0;  // in the file, or in the chunk for a record inside one
  std::uint32_t data_len = 0;
  std::uint64_t end = 0;  // the next record's start
};

std::uint32_t u32At(const std::uint8_t* p) {
  std::uint32_t v;
  std::memcpy(&v, p, 4);  // bags are little-endian, as every host ROS 1 runs on
  return v;
}

// A record's header starting at `at` in bytes[0, size): its fields, each within the header, and
// its data length, all within the bytes (its data is the caller's to bound). Empty string when
// whole; otherwise what is wrong.
std::string parseHeader(const std::uint8_t* bytes, std::uint64_t size, std::uint64_t at, Record& r) {
  if (at > size || size - at < 4) return "a record's header length past the end";
  const std::uint32_t header_len = u32At(bytes + at);
  if (size - at - 4 < std::uint64_t(header_len) + 4)
    return "a header of " + std::to_string(header_len) + " bytes past the end";
  const std::uint8_t* h = bytes + at + 4;
  r.fields.clear();
  for (std::uint32_t i = 0; i < header_len;) {
    if (header_len - i < 4) return "a header field's length cut off";
    const std::uint32_t n = u32At(h + i);
    i += 4;
    if (n > header_len - i) return "a header field of " + std::to_string(n) + " bytes past its header";
    const std::string field(reinterpret_cast<const char*>(h + i), n);
    const auto eq = field.find('=');
    if (eq == std::string::npos) return "a header field without '='";
    r.fields[field.substr(0, eq)] = field.substr(eq + 1);
    i += n;
  }
  const std::uint64_t data_len_at = at + 4 + header_len;
  r.data_len = u32At(bytes + data_len_at);
  r.data_at = data_len_at + 4;
  r.end = r.data_at + r.data_len;
  return "";
}

template <typename T>
bool field(const Record& r, const std::string& name, T& value) {
  const auto it = r.fields.find(name);
  if (it == r.fields.end() || it->second.size() != sizeof(T)) return false;
  std::memcpy(&value, it->second.data(), sizeof(T));
  return true;
}

bool isOp(const Record& r, std::uint8_t op) {
  std::uint8_t v = 0;
  return field(r, "op", v) && v == op;
}

class BagWalk {
 public:
  explicit BagWalk(const std::string& file) : file_(file), in_(file, std::ios::binary) {
    in_.seekg(0, std::ios::end);
    const std::streamoff size = in_.tellg();
    if (!in_ || size < 0) throw InputError(file + ": cannot read the file");
    size_ = static_cast<std::uint64_t>(size);
  }

  void run() {
    const Record header = fileRecord(kBagHeaderAt, kBagHeader, "the bag header");
    std::uint64_t index_at = 0;
    std::uint32_t connections = 0, chunks = 0;
    if (!field(header, "index_pos", index_at) || !field(header, "conn_count", connections) ||
        !field(header, "chunk_count", chunks))
      fail(kBagHeaderAt, "the bag header lacks index_pos, conn_count or chunk_count");
    if (index_at == 0) return;  // unindexed: rosbag_storage refuses it with its own reason
    if (index_at >= size_)
      throw InputError(file_ + ": the bag is truncated: its index at byte " + std::to_string(index_at) +
                       " lies past its end (" + std::to_string(size_) +
                       " bytes): its recording was cut off (rosbag reindex repairs one)");
    std::uint64_t at = index_at;
    for (std::uint32_t i = 0; i < connections; ++i) at = fileRecord(at, kConnection, "a connection record").end;
    std::vector<std::pair<std::uint64_t, std::uint32_t>> chunk_infos;  // chunk position, connections in it
    for (std::uint32_t i = 0; i < chunks; ++i) {
      const Record info = fileRecord(at, kChunkInfo, "a chunk info record");
      std::uint64_t chunk_at = 0;
      std::uint32_t count = 0;
      if (!field(info, "chunk_pos", chunk_at) || !field(info, "count", count) ||
          std::uint64_t(count) * 8 != info.data_len)
        fail(at, "a chunk info record without chunk_pos, or its count not its data's");
      chunk_infos.emplace_back(chunk_at, count);
      at = info.end;
    }
    for (const auto& [chunk_at, count] : chunk_infos) checkChunk(chunk_at, count);
  }

 private:
  [[noreturn]] void fail(std::uint64_t at, const std::string& what) const {
    throw InputError(file_ + ": a truncated or corrupt ROS bag (at byte " + std::to_string(at) + ": " + what + ")");
  }

  std::vector<std::uint8_t> readBytes(std::uint64_t at, std::uint64_t n) {
    std::vector<std::uint8_t> bytes(n);
    in_.clear();
    in_.seekg(static_cast<std::streamoff>(at));
    in_.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(n));
    if (!in_) fail(at, "cannot read " + std::to_string(n) + " bytes");
    return bytes;
  }

  // The record at `at` in the file, of kind `op`; its data is not read.
  Record fileRecord(std::uint64_t at, std::uint8_t op, const std::string& what) {
    if (at > size_ || size_ - at < 8) fail(at, what + " past the end of the file");
    const std::uint32_t header_len = u32At(readBytes(at, 4).data());
    if (size_ - at - 4 < std::uint64_t(header_len) + 4) fail(at, what + "'s header past the end of the file");
    // The header and the data length, parsed as if they began at 0.
    const std::vector<std::uint8_t> head = readBytes(at, 4 + std::uint64_t(header_len) + 4);
    Record r;
    if (const std::string error = parseHeader(head.data(), head.size(), 0, r); !error.empty())
      fail(at, what + ": " + error);
    r.data_at += at, r.end += at;
    if (r.data_len > size_ - r.data_at) fail(at, what + "'s data past the end of the file");
    if (!isOp(r, op)) fail(at, "not " + what);
    return r;
  }

  std::vector<std::uint8_t> chunkData(std::uint64_t at, const Record& chunk) {
    std::string compression;
    const auto it = chunk.fields.find("compression");
    if (it != chunk.fields.end()) compression = it->second;
    std::uint32_t size = 0;
    if (!field(chunk, "size", size)) fail(at, "a chunk without its size");
    if (size > kLargestChunk) fail(at, "a chunk of " + std::to_string(size) + " bytes");
    std::vector<std::uint8_t> stored = readBytes(chunk.data_at, chunk.data_len);
    if (compression == "none") {
      if (size != chunk.data_len) fail(at, "an uncompressed chunk whose size is not its data's");
      return stored;
    }
    std::vector<std::uint8_t> data(size);
    unsigned int out = size;
    bool ok = false;
    if (compression == "bz2") {
      ok = BZ2_bzBuffToBuffDecompress(reinterpret_cast<char*>(data.data()), &out,
                                      reinterpret_cast<char*>(stored.data()), chunk.data_len, 0, 0) == BZ_OK;
    } else if (compression == "lz4") {
      ok = roslz4_buffToBuffDecompress(reinterpret_cast<char*>(stored.data()), chunk.data_len,
                                       reinterpret_cast<char*>(data.data()), &out) == ROSLZ4_OK;
    } else {
      fail(at, "a chunk compressed with '" + compression + "' (bags use none, bz2 or lz4)");
    }
    if (!ok || out != size) fail(at, "a " + compression + " chunk that does not decompress to its size");
    return data;
  }

  // The chunk's records, each within it, and the index records after it: every offset the start
  // of a message record of the index's connection.
  void checkChunk(std::uint64_t at, std::uint32_t index_records) {
    const Record chunk = fileRecord(at, kChunk, "a chunk");
    const std::vector<std::uint8_t> data = chunkData(at, chunk);
    std::map<std::uint32_t, std::uint32_t> messages;  // offset -> connection
    for (std::uint64_t offset = 0; offset < data.size();) {
      Record r;
      std::string error = parseHeader(data.data(), data.size(), offset, r);
      if (error.empty() && r.data_len > data.size() - r.data_at) error = "its data past the chunk's end";
      if (!error.empty()) fail(at, "the chunk's record at " + std::to_string(offset) + ": " + error);
      std::uint32_t connection = 0;
      if (isOp(r, kMessageData) && field(r, "conn", connection))
        messages[static_cast<std::uint32_t>(offset)] = connection;
      offset = r.end;
    }
    std::uint64_t next = chunk.end;
    for (std::uint32_t i = 0; i < index_records; ++i) {
      const Record index = fileRecord(next, kIndexData, "the chunk's index record");
      std::uint32_t connection = 0, count = 0;
      if (!field(index, "conn", connection) || !field(index, "count", count) ||
          std::uint64_t(count) * 12 != index.data_len)
        fail(next, "an index record without conn, or its count not its data's");
      const std::vector<std::uint8_t> entries = readBytes(index.data_at, index.data_len);
      for (std::uint32_t k = 0; k < count; ++k) {
        const std::uint32_t offset = u32At(entries.data() + std::size_t{12} * k + 8);
        const auto m = messages.find(offset);
        if (m == messages.end() || m->second != connection)
          fail(next, "an index entry at offset " + std::to_string(offset) +
                         ", not a message of its connection in the chunk at " + std::to_string(at));
      }
      next = index.end;
    }
  }

  std::string file_;
  std::ifstream in_;
  std::uint64_t size_ = 0;
};

}  // namespace

void checkBagStructure(const std::string& file) { BagWalk(file).run(); }

}  // namespace cellplan::perception::bag
