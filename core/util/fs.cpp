#include "core/util/fs.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "core/util/problem.hpp"

namespace gd {

std::string errno_message(const std::string& what, const std::filesystem::path& path) {
  return path.string() + ": " + what + ": " + std::strerror(errno);
}

static const char* file_kind(mode_t mode) {
  if (S_ISDIR(mode)) return "a folder";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

InputFile InputFile::open(const std::filesystem::path& path) {
  // O_NONBLOCK: opening a FIFO for reading would otherwise wait for a writer.
  int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK | O_NOCTTY);
  if (fd < 0) {
    std::string why = errno == ENOENT ? "file not found" : std::string("cannot open: ") + std::strerror(errno);
    throw InputError(path.string(), 0, "", why);
  }
  struct stat st {};
  const bool examined = ::fstat(fd, &st) == 0;
  if (!examined || !S_ISREG(st.st_mode)) {
    const std::string kind = examined ? file_kind(st.st_mode) : "a file that cannot be examined";
    ::close(fd);
    throw InputError(path.string(), 0, "", "expected a regular file, found " + kind);
  }
  const int flags = ::fcntl(fd, F_GETFL);
  if (flags >= 0) ::fcntl(fd, F_SETFL, flags & ~O_NONBLOCK);
  InputFile f;
  f.path_ = path;
  f.fd_ = fd;
  f.size_ = static_cast<std::uint64_t>(st.st_size);
  return f;
}

InputFile::InputFile(InputFile&& o) noexcept : path_(std::move(o.path_)), fd_(o.fd_), size_(o.size_) { o.fd_ = -1; }

InputFile::~InputFile() {
  if (fd_ >= 0) ::close(fd_);
}

void InputFile::check_size(std::uint64_t max_bytes) const {
  if (size_ > max_bytes)
    throw InputError(path_.string(), 0, "",
                     "expected a file of at most " + std::to_string(max_bytes) + " bytes, found " +
                         std::to_string(size_) + " bytes");
}

std::string InputFile::read(std::size_t n) {
  std::string out(n, '\0');
  std::size_t got = 0;
  while (got < n) {
    ssize_t r = ::read(fd_, out.data() + got, n - got);
    if (r < 0) {
      if (errno == EINTR) continue;
      throw InputError(path_.string(), 0, "", std::string("cannot read: ") + std::strerror(errno));
    }
    if (r == 0) break;
    got += static_cast<std::size_t>(r);
  }
  out.resize(got);
  return out;
}

std::string read_file(const std::filesystem::path& path, std::uint64_t max_bytes) {
  InputFile f = InputFile::open(path);
  f.check_size(max_bytes);
  return f.read(static_cast<std::size_t>(f.size()));
}

static void write_all(int fd, std::string_view data, const std::filesystem::path& path) {
  while (!data.empty()) {
    ssize_t w = ::write(fd, data.data(), data.size());
    if (w < 0) {
      if (errno == EINTR) continue;
      throw IoError(errno_message("write failed", path));
    }
    data.remove_prefix(static_cast<std::size_t>(w));
  }
}

void fsync_directory(const std::filesystem::path& dir) {
  int fd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) throw IoError(errno_message("cannot open folder for fsync", dir));
  int rc = ::fsync(fd);
  int saved = errno;
  ::close(fd);
  // Some file systems refuse fsync on folders (EINVAL); the rename is then as durable as it gets.
  if (rc != 0 && saved != EINVAL) {
    errno = saved;
    throw IoError(errno_message("fsync of folder failed", dir));
  }
}

void atomic_write_file(const std::filesystem::path& path, std::string_view content) {
  atomic_write_file(path, std::span<const std::string_view>(&content, 1));
}

void atomic_write_file(const std::filesystem::path& path, std::span<const std::string_view> pieces) {
  std::filesystem::path dir = path.parent_path();
  std::filesystem::path tmp = dir / ("." + path.filename().string() + ".tmp." + std::to_string(::getpid()));
  int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw IoError(errno_message("cannot create temporary file", tmp));
  try {
    for (std::string_view piece : pieces) write_all(fd, piece, tmp);
    if (::fsync(fd) != 0) throw IoError(errno_message("fsync failed", tmp));
  } catch (...) {
    ::close(fd);
    ::unlink(tmp.c_str());
    throw;
  }
  if (::close(fd) != 0) {
    ::unlink(tmp.c_str());
    throw IoError(errno_message("close failed", tmp));
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    std::string msg = errno_message("cannot rename temporary file into place", path);
    ::unlink(tmp.c_str());
    throw IoError(msg);
  }
  fsync_directory(dir);
}

bool is_writable_directory(const std::filesystem::path& dir) {
  std::error_code ec;
  return std::filesystem::is_directory(dir, ec) && ::access(dir.c_str(), W_OK) == 0;
}

}  // namespace gd
