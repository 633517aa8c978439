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
  for (auto& e : std::filesystem::directory_iterator(d.path())) { (void)e; ++files; }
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
