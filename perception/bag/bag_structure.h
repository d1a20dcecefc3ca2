// A ROS 1 bag's record structure checked before rosbag_storage reads it.
//
// Why: rosbag_storage trusts the offsets of a bag's index: a message is read from the chunk at the
// offset its index record gives, with the record's own lengths, and none of them is checked
// against the chunk's size, so a corrupt offset or length (a bag cut and mended, a disk fault)
// reads outside the chunk and kills the process. This check walks the bag as rosbag_storage
// will (the file header, the connection and chunk-info records at its index position, each
// chunk and the index records after it) and refuses the bag, naming the record, unless every
// record lies inside its file or chunk and every index offset is the start of a message record
// of its chunk. It reads the file once, chunk by chunk (bz2 and lz4 chunks are decompressed).
#pragma once

#include <string>

namespace cellplan::perception::bag {

// Throws geometry::InputError naming the file, the record and what is wrong.
void checkBagStructure(const std::string& file);

}  // namespace cellplan::perception::bag
