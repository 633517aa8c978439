// Where `gazedrop` with no argument finds sample_data/: the working directory, beside the
// executable, then the source tree the binary was built from.
#pragma once
#include <filesystem>
#include <optional>

namespace gd::app {
std::optional<std::filesystem::path> find_sample_data(const char* argv0);
}
