#include "app/sample_data.hpp"

#include <unistd.h>

#include "core/drive/dataset.hpp"

namespace gd::app {

namespace fs = std::filesystem;

std::optional<fs::path> find_sample_data(const char* argv0) {
  std::error_code ec;
  std::vector<fs::path> candidates = {fs::current_path(ec) / "sample_data"};
  fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) exe = fs::absolute(argv0, ec);
  if (!exe.empty()) candidates.push_back(exe.parent_path() / "sample_data");
  candidates.push_back(fs::path(GAZEDROP_SOURCE_DIR) / "sample_data");
  for (const auto& c : candidates)
    if (is_dataset_folder(c) || is_drive_folder(c)) return c;
  return std::nullopt;
}

}  // namespace gd::app
