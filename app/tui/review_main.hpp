// `gazedrop review PATH...` (and `gazedrop` with no argument): the review TUI's entry point.
#pragma once
#include <filesystem>
#include <vector>

namespace gd::app {
int run_review(const std::vector<std::filesystem::path>& paths);
}
