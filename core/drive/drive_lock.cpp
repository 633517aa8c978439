#include "core/drive/drive_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>

#include "core/util/problem.hpp"

namespace gd {

DriveLock::DriveLock(DriveLock&& o) noexcept { *this = std::move(o); }

DriveLock& DriveLock::operator=(DriveLock&& o) noexcept {
  if (this != &o) {
    release();
    fd_ = o.fd_;
    o.fd_ = -1;
  }
  return *this;
}

DriveLock::~DriveLock() { release(); }

void DriveLock::release() {
  if (fd_ >= 0) {
    ::flock(fd_, LOCK_UN);
    ::close(fd_);
    fd_ = -1;
  }
}

DriveLock DriveLock::acquire(const std::filesystem::path& drive_dir) {
  auto path = drive_dir / ".lock";
  int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0)
    throw InputError(path.string(), 0, "",
                     std::string("cannot take the edit lock: ") + std::strerror(errno) + " (is the folder read-only?)");
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    char buf[32] = {0};
    ssize_t r = ::pread(fd, buf, sizeof buf - 1, 0);
    ::close(fd);
    std::string pid = r > 0 ? std::string(buf, static_cast<std::size_t>(r)) : "unknown";
    while (!pid.empty() && (pid.back() == '\n' || pid.back() == ' ')) pid.pop_back();
    throw InputError(drive_dir.string(), 0, "",
                     "the drive is being edited by another gazedrop (pid " + pid + "); close it there first");
  }
  std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(fd, 0) == 0 && ::pwrite(fd, pid.data(), pid.size(), 0) < 0) {
  }
  DriveLock l;
  l.fd_ = fd;
  return l;
}

}  // namespace gd
