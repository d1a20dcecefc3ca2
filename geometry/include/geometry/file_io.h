#pragma once
// Whole-file reads and atomic writes: an output file is either complete or absent.

#include <filesystem>
#include <string>

namespace cellplan::geometry {

std::string readTextFile(const std::filesystem::path& file);  // throws InputError naming the file
// Writes to FILE.tmp, then renames over FILE. Throws InputError when it cannot.
void writeFileAtomically(const std::filesystem::path& file, const std::string& text);

}  // namespace cellplan::geometry
