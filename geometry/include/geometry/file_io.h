#pragma once
// Whole-file reads and atomic writes: an output file is either complete or absent; an output
// folder is refused when it holds something the user did not say to replace.

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace cellplan::geometry {

std::string readTextFile(const std::filesystem::path& file);  // throws InputError naming the file
// Writes to FILE.tmp, then renames over FILE. Throws InputError when it cannot (FILE a folder,
// its folder missing or not writable); the .tmp never stays behind.
void writeFileAtomically(const std::filesystem::path& file, const std::string& text);

// Throws InputError naming the file unless it is a regular file of at most max_bytes: checked
// before a library (assimp, PCL, OpenCV, yaml-cpp) reads it.
void checkInputFile(const std::filesystem::path& file, std::uintmax_t max_bytes);

// JSON nesting deeper than this is refused before a parser sees it: nlohmann's parser recurses
// once per level, so a file of 100,000 '[' overflows the stack. The project's files nest < 10 deep.
constexpr int kMaxJsonDepth = 64;
// Larger JSON files are refused before they are read (the largest the project writes, a plan of
// a long task, is a few MB).
constexpr std::uintmax_t kMaxJsonBytes = 256u << 20;
// Throws InputError naming `where` when the text's [ and { (outside strings) nest deeper than
// kMaxJsonDepth. Says nothing about the rest of the syntax: the parser checks that.
void checkJsonDepth(std::string_view text, const std::string& where);
// The text of a JSON file for a parser: a regular file, at most kMaxJsonBytes, nested within
// kMaxJsonDepth. Every reader of a JSON input file goes through this. Throws InputError.
std::string readJsonText(const std::filesystem::path& file);

// The folder a command is told to write (-o DIR, DIR/ the same), absolute and normalised, checked
// before any work: refused (InputError naming `flag`) when it is a file, when it is a folder that
// holds anything and `force` is not given, and when it is or holds the current folder (replacing
// it would leave the shell in a deleted folder). An absent or empty folder is fine. The command
// then writes a temporary sibling and moves it into place with replaceFolder.
std::filesystem::path checkOutputFolder(const std::filesystem::path& dir, bool force, const std::string& flag);
// `complete` (a folder written whole) into `target`'s place: an old target is moved aside first
// and removed only once the new one is there. Throws InputError when it cannot.
void replaceFolder(const std::filesystem::path& complete, const std::filesystem::path& target);
// The temporary sibling folder to write `target` in ("." + name + ".tmp-" + pid), removed first
// if a killed run of the same pid left it.
std::filesystem::path temporarySibling(const std::filesystem::path& target);
// A file a command is told to write: refused (InputError naming `flag`) when it names a folder
// (an existing one, or a path ending in '/') or its folder does not exist.
void checkOutputFile(const std::filesystem::path& file, const std::string& flag);

}  // namespace cellplan::geometry
