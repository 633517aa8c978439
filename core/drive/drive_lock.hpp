// <drive>/.lock held with flock(2) by the one editor of a drive. The kernel drops the lock when
// its holder dies, so a lock left by a killed process blocks nobody; the pid inside is for messages.
#pragma once
#include <filesystem>
#include <string>

namespace gd {

class DriveLock {
 public:
  DriveLock() = default;
  DriveLock(DriveLock&& o) noexcept;
  DriveLock& operator=(DriveLock&& o) noexcept;
  ~DriveLock();

  // Takes the lock or throws InputError: "<drive>: being edited by pid N (...)".
  static DriveLock acquire(const std::filesystem::path& drive_dir);
  bool held() const { return fd_ >= 0; }
  void release();

 private:
  int fd_ = -1;
};

}  // namespace gd
