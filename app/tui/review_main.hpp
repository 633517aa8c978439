// `gazedrop review PATH... [--compare MODEL_B]` (and `gazedrop` with no argument): the review TUI's
// entry point.
#pragma once
#include <filesystem>
#include <optional>
#include <vector>

namespace gd::app {
// `compare`: model B, run beside the dataset's model A on the same frames (docs/review-tui.md).
int run_review(const std::vector<std::filesystem::path>& paths,
               const std::optional<std::filesystem::path>& compare = std::nullopt);
}  // namespace gd::app
