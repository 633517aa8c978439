// File-system helpers for data safety: whole-file reads with clear errors, and atomic replacement
// (temporary file in the same folder, fsync, rename, fsync of the folder).
#pragma once
#include <cstdint>
#include <filesystem>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>

namespace gd {

// A failed system call on a path: the message names the path, the operation and strerror.
class IoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The most read_file reads by default; a file's own format may set a lower cap.
inline constexpr std::uint64_t default_max_file_bytes = std::uint64_t(2) << 30;  // 2 GiB

// A regular file open for reading. Opening never blocks (O_NONBLOCK until fstat shows a regular file)
// and refuses anything else (a FIFO, /dev/zero, a folder) with an InputError naming the file, so
// that no input can hang or grow without bound.
class InputFile {
 public:
  static InputFile open(const std::filesystem::path& path);
  InputFile(InputFile&& o) noexcept;
  InputFile& operator=(InputFile&& o) = delete;
  InputFile(const InputFile&) = delete;
  ~InputFile();

  std::uint64_t size() const { return size_; }  // at open
  // Reads up to n bytes from the current position (fewer only at the end of the file).
  std::string read(std::size_t n);
  // An InputError naming the file when its size is above max_bytes.
  void check_size(std::uint64_t max_bytes) const;

 private:
  InputFile() = default;
  std::filesystem::path path_;
  int fd_ = -1;
  std::uint64_t size_ = 0;
};

// The whole of a regular file of at most max_bytes (read_file never reads more than the size it
// found at open). Throws InputError (file-level problem) when the file is missing, unreadable, not
// a regular file or too large.
std::string read_file(const std::filesystem::path& path, std::uint64_t max_bytes = default_max_file_bytes);

// Replaces `path` with `content` atomically: readers see the old or the new file, never a mix,
// and after return the new content is durable. Throws IoError.
void atomic_write_file(const std::filesystem::path& path, std::string_view content);
// The same with the content given as consecutive pieces (a big file written without first copying
// it into one string).
void atomic_write_file(const std::filesystem::path& path, std::span<const std::string_view> pieces);

// fsync(2) on a folder, so that a rename inside it is durable. Throws IoError.
void fsync_directory(const std::filesystem::path& dir);

// Whether we may create files in `dir` (exists, is a folder, and access(W_OK)).
bool is_writable_directory(const std::filesystem::path& dir);

std::string errno_message(const std::string& what, const std::filesystem::path& path);

}  // namespace gd
