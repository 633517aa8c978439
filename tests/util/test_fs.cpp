#include <gtest/gtest.h>
#include <sys/stat.h>

#include "core/util/fs.hpp"
#include "core/util/problem.hpp"
#include "tests/support/temp_dir.hpp"

using namespace gd;

TEST(Fs, AtomicWriteReplacesAndLeavesNoTemporary) {
  test::TempDir d;
  atomic_write_file(d / "a.json", "one");
  atomic_write_file(d / "a.json", "two");
  EXPECT_EQ(read_file(d / "a.json"), "two");
  int files = 0;
  for (auto& e : std::filesystem::directory_iterator(d.path())) {
    (void)e;
    ++files;
  }
  EXPECT_EQ(files, 1);
}

TEST(Fs, AtomicWriteIntoReadOnlyFolderThrowsAndKeepsOld) {
  if (::geteuid() == 0) GTEST_SKIP() << "root ignores folder permissions";
  test::TempDir d;
  atomic_write_file(d / "a", "old");
  ::chmod(d.path().c_str(), 0555);
  EXPECT_THROW(atomic_write_file(d / "a", "new"), IoError);
  ::chmod(d.path().c_str(), 0755);
  EXPECT_EQ(read_file(d / "a"), "old");
}

TEST(Fs, ReadMissingFileNamesIt) {
  try {
    read_file("/nonexistent/zz.csv");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/zz.csv: file not found"), std::string::npos);
  }
}

// Files that never end or never open: a FIFO would block read_file forever and /dev/zero grow the
// buffer without bound; both are refused at once, naming the kind of file.
TEST(Fs, ReadRefusesFifosAndDevicesWithoutBlocking) {
  test::TempDir d;
  ASSERT_EQ(::mkfifo((d / "fifo").c_str(), 0644), 0);
  for (const auto& [path, kind] : {std::pair<std::string, std::string>{(d / "fifo").string(), "a FIFO"},
                                   {"/dev/zero", "a character device"},
                                   {d.path().string(), "a folder"}}) {
    try {
      read_file(path);
      ADD_FAILURE() << "read " << path;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(path + ": expected a regular file, found " + kind), std::string::npos)
          << e.what();
    }
  }
}

TEST(Fs, ReadRefusesAFileAboveItsCapBeforeReadingIt) {
  test::TempDir d;
  test::write_text(d / "big", std::string(100, 'x'));
  try {
    read_file(d / "big", 64);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("big: expected a file of at most 64 bytes, found 100 bytes"),
              std::string::npos)
        << e.what();
  }
  EXPECT_EQ(read_file(d / "big", 100).size(), 100u);
}
