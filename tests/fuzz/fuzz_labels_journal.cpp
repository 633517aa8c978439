// labels.journal of the fixed drive (no labels.json: generation 0), read and replayed read-only.
#include "core/labels/journal.hpp"
#include "core/labels/label_store.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace gd::fuzz;
  static const auto dir = write_fixed_drive("drive");
  write_bytes(dir / "labels.journal", as_view(data, size));
  try {
    gd::Problems problems;
    (void)gd::read_journal(dir / "labels.journal", problems);
    gd::Drive d = gd::Drive::open(dir, problems);
    auto store = gd::LabelStore::open_read_only(d, problems);
    (void)store.hash();
  }
  GD_FUZZ_EXPECTED_ERRORS
  return 0;
}
