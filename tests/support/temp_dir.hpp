// Test helpers: a temporary folder removed at scope end, file edits, running the gazedrop binary.
#pragma once
#include <filesystem>
#include <string>

namespace gd::test {

class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

std::string read_text(const std::filesystem::path& p);
void write_text(const std::filesystem::path& p, const std::string& text);
// Replaces the first occurrence of `from` by `to` in the file; fails the test when absent.
void replace_in_file(const std::filesystem::path& p, const std::string& from, const std::string& to);

struct RunResult {
  int exit_code = -1;
  std::string out, err;
};
// Runs a shell command line, capturing stdout and stderr.
RunResult run(const std::string& command_line);
std::string shell_quote(const std::string& s);

}  // namespace gd::test
