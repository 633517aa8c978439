// make_fixture_drive OUT_DIR [FRAMES]: writes one fixture drive (see fixture_drive.hpp).
#include <cstdlib>
#include <iostream>

#include "tools/fixture_drive.hpp"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: make_fixture_drive OUT_DIR [FRAMES]\n";
    return 2;
  }
  gd::fixture::FixtureOptions o;
  o.width = 320;
  o.height = 160;
  if (argc > 2) o.frames = std::atol(argv[2]);
  gd::fixture::write_fixture_drive(argv[1], o);
  return 0;
}
