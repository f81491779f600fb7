#pragma once
// Files written whole or not at all: each goes to a temporary name next to its target
// (".NAME.tmp", never matched by a reader's pattern), is flushed to the disk with every
// error checked (a full disk, a file-size limit), and is renamed over the target. A reader
// sees the old file or the new one, never a truncated one; a failed write says which file.

#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>

namespace mpapic {

// A file could not be written (exit 1): the message names the file and the system's reason.
class WriteError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A path the user gave cannot be used (exit 2, bad input): a file where a directory is
// expected, a directory we cannot create or write in.
class PathError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// ".NAME.tmp" in the target's directory (same file system, so the rename is atomic).
std::filesystem::path temporary_name(const std::filesystem::path& file);

// `write` produces the temporary (its argument); then it is synced and renamed to `file`.
// Any exception or a missing temporary leaves `file` as it was and throws WriteError.
void write_through_temporary(const std::filesystem::path& file,
                             const std::function<void(const std::filesystem::path& temporary)>& write);

// The text as the whole content of `file`, through a temporary.
void write_text_file(const std::filesystem::path& file, const std::string& text);

// Throws PathError naming `dir` unless it is (or can be made) a directory we can write in.
void require_writable_directory(const std::filesystem::path& dir, const std::string& what);

}  // namespace mpapic
