// File-system helpers for data safety: whole-file reads with clear errors, and atomic replacement
// (temporary file in the same folder, fsync, rename, fsync of the folder).
#pragma once
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>

namespace gd {

// A failed system call on a path: the message names the path, the operation and strerror.
class IoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Throws InputError (file-level problem) when the file is missing or unreadable.
std::string read_file(const std::filesystem::path& path);

// Replaces `path` with `content` atomically: readers see the old or the new file, never a mix,
// and after return the new content is durable. Throws IoError.
void atomic_write_file(const std::filesystem::path& path, std::string_view content);

// fsync(2) on a folder, so that a rename inside it is durable. Throws IoError.
void fsync_directory(const std::filesystem::path& dir);

// Whether we may create files in `dir` (exists, is a folder, and access(W_OK)).
bool is_writable_directory(const std::filesystem::path& dir);

std::string errno_message(const std::string& what, const std::filesystem::path& path);

}  // namespace gd
