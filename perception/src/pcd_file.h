#pragma once
// PCD files (PCL's point cloud format, version 0.7), read without PCL. This header is the
// reference for what the reader takes; tests/perception/test_pcd_file.cpp holds it to PCL's reader.
//
// The header: a line per key, the key then its words, '#' lines are comments; keys in any order,
// each once, up to DATA (at most 64 KiB of header, printable ASCII):
//   VERSION    any word (PCL writes 0.7)
//   FIELDS     1 to 256 field names; x, y, z among them, 32-bit floats with COUNT 1; `label`, when
//              there, is read too
//   SIZE       bytes of one value of each field: 4 or 8 for TYPE F, 1, 2, 4 or 8 for I and U
//   TYPE       F (float), I (signed integer) or U (unsigned integer) for each field
//   COUNT      values of each field in a point, 1 to 2^20 (default 1); a point is at most 1 MiB
//   WIDTH      points in a row, HEIGHT rows (1: an unorganised cloud); WIDTH x HEIGHT <= 50 M
//   VIEWPOINT  tx ty tz qw qx qy qz: the sensor's pose in the cloud's frame, finite, the quaternion
//              of norm 1 within 1e-3 (default: identity)
//   POINTS     WIDTH x HEIGHT
//   DATA       ascii, binary or binary_compressed; the data start on the next line
// The data, the points row after row:
//   ascii              a line per point: its values in FIELDS order, COUNT of each, between blanks
//                      (spaces, tabs, carriage returns). A value is a decimal number (nan, inf
//                      too; not hexadecimal), stored as its field's type would hold it: floats
//                      rounded, integers truncated towards zero and clamped to their type's range.
//                      Lines of blanks are skipped; lines after the last point are ignored.
//   binary             each point's values in FIELDS order, little-endian, nothing between them
//   binary_compressed  two little-endian uint32, the LZF-compressed size and the uncompressed
//                      size (POINTS x a point's bytes), then the compressed bytes (liblzf's
//                      format) of the binary data transposed: every point's first field, then
//                      every point's second field, and so on
// Where PCL's reader reads otherwise, only garbage is at stake: it takes a line of blanks for a
// zero point, casts an integer out of its type's range (undefined), and with "_" (padding) fields
// in binary_compressed data lays them out differently (their uncompressed size is refused here).
#include <Eigen/Geometry>
#include <filesystem>

#include "perception/point_cloud.h"

namespace cellplan::perception {

struct PcdViewpoint {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  bool identity() const;
};

// A cloud as the file has it: its x, y, z values (NaN and infinities too, at any distance), the
// first value of the `label` field reinterpreted as a uint32 (little-endian, zero-extended: a
// 1-byte label -1 is 255) where there is one, organised as WIDTH x HEIGHT.
struct PcdFile {
  PointCloud cloud;
  PcdViewpoint viewpoint;
};

// Throws InputError naming the file and the problem: a header that breaks the rules above or does
// not fit the file's length (binary: POINTS x a point's bytes; binary_compressed: its sizes), an
// ascii line that is not its point's values, compressed data that do not decompress to their size.
PcdFile readPcdFile(const std::filesystem::path& file);

}  // namespace cellplan::perception
