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

std::string read_file(const std::filesystem::path& path) {
  int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    std::string why = errno == ENOENT ? "file not found" : std::string("cannot open: ") + std::strerror(errno);
    throw InputError(path.string(), 0, "", why);
  }
  std::string out;
  struct stat st {};
  if (::fstat(fd, &st) == 0 && st.st_size > 0) out.reserve(static_cast<std::size_t>(st.st_size));  // one allocation
  char buf[1 << 16];
  while (true) {
    ssize_t r = ::read(fd, buf, sizeof buf);
    if (r < 0) {
      if (errno == EINTR) continue;
      std::string why = std::string("cannot read: ") + std::strerror(errno);
      ::close(fd);
      throw InputError(path.string(), 0, "", why);
    }
    if (r == 0) break;
    out.append(buf, static_cast<std::size_t>(r));
  }
  ::close(fd);
  return out;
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
  std::filesystem::path dir = path.parent_path();
  std::filesystem::path tmp = dir / ("." + path.filename().string() + ".tmp." + std::to_string(::getpid()));
  int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw IoError(errno_message("cannot create temporary file", tmp));
  try {
    write_all(fd, content, tmp);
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
