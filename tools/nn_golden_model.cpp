// nn_golden_model OUT.gdm: writes the seeded driving model of the golden test (tools/nn_golden.hpp),
// which tools/torch_golden.py reads by docs/model-format.md. Refuses to overwrite without --force.
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>

#include "core/util/fs.hpp"
#include "tools/nn_golden.hpp"

int main(int argc, char** argv) {
  const char* out = nullptr;
  bool force = false;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--force") == 0)
      force = true;
    else if (!out && argv[i][0] != '-')
      out = argv[i];
    else {
      std::cerr << "usage: nn_golden_model OUT.gdm [--force]\n";
      return 2;
    }
  }
  if (!out) {
    std::cerr << "usage: nn_golden_model OUT.gdm [--force]\n";
    return 2;
  }
  if (std::filesystem::exists(out) && !force) {
    std::cerr << out << ": exists (use --force to overwrite)\n";
    return 1;
  }
  try {
    gd::nn::ThreadPool pool(1);
    gd::nn::PilotNet follow = gd::golden::make_network(pool, gd::golden::follow_seed);
    gd::nn::PilotNet overtake = gd::golden::make_network(pool, gd::golden::overtake_seed);
    gd::nn::save_driving_model(out, gd::golden::model_info(), follow, &overtake);
    std::printf("%s: follow params crc32 %08x, overtake params crc32 %08x\n", out, gd::golden::parameter_crc32(follow),
                gd::golden::parameter_crc32(overtake));
  } catch (const std::exception& e) {
    std::cerr << e.what() << "\n";
    return 1;
  }
  return 0;
}
