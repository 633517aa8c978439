// Random damage to model files (flipped, overwritten, inserted and cut bytes; half of the files with
// same-length damage in the JSON header and the CRC recomputed, so that it reaches the JSON, tensor
// table and driving-model checks): every file is either
// accepted or refused with an InputError, never a crash or another exception. Deterministic (seeded).
#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "core/nn/driving_model.hpp"
#include "core/nn/model_file.hpp"
#include "core/util/hash.hpp"

using namespace gd::nn;

TEST(ModelFileFuzz, DamagedFilesAreAcceptedOrRefusedNeverCrash) {
  // A driving header over tiny tensors: small enough for thousands of parses, and it reaches every
  // header and tensor check.
  std::vector<float> values(64, 0.5f);
  std::vector<TensorRef> tensors = {{"follow/conv1.weight", {24, 1, 1, 1}, values.data()},
                                    {"follow/conv1.bias", {24}, values.data()},
                                    {"overtake/fc4.bias", {1}, values.data()}};
  const std::string good = encode_model_file(driving_model_header(DrivingModelInfo{}), tensors);
  const std::uint32_t header_len = [&] {
    std::uint32_t h;
    std::memcpy(&h, good.data() + 12, 4);
    return h;
  }();
  ThreadPool pool(1);
  std::mt19937_64 rng(20190404);
  int refused = 0, accepted = 0;
  for (int iter = 0; iter < 3000; ++iter) {
    std::string s = good;
    const int edits = 1 + static_cast<int>(rng() % 4);
    if (iter % 2 == 0) {
      // Same-length damage inside the JSON header, with the CRC recomputed: reaches the JSON, tensor
      // table and driving-model checks.
      for (int e = 0; e < edits; ++e) {
        const std::size_t at = 24 + rng() % header_len;
        s[at] = rng() % 2 ? static_cast<char>(s[at] ^ (1 << (rng() % 8))) : "{}[]\",:0-9e.x\\ "[rng() % 16];
      }
      const std::uint32_t crc = gd::crc32(s.data(), s.size() - 4);
      std::memcpy(s.data() + s.size() - 4, &crc, 4);
    } else {
      // Anything anywhere (flip, insert, erase, cut), the CRC recomputed half of the time.
      for (int e = 0; e < edits && !s.empty(); ++e) {
        const std::size_t at = rng() % s.size();
        switch (rng() % 4) {
          case 0:
            s[at] = static_cast<char>(s[at] ^ (1 << (rng() % 8)));
            break;
          case 1:
            s.insert(at, 1, static_cast<char>(rng()));
            break;
          case 2:
            s.erase(at, 1 + rng() % 8);
            break;
          default:
            s.resize(at);
            break;
        }
      }
      if (rng() % 2 && s.size() >= 28) {
        const std::uint32_t crc = gd::crc32(s.data(), s.size() - 4);
        std::memcpy(s.data() + s.size() - 4, &crc, 4);
      }
    }
    try {
      DrivingModel m = driving_model_from(ModelFile::parse(s, "fuzz.gdm"), pool);
      ++accepted;
    } catch (const gd::InputError& e) {
      ++refused;
      ASSERT_NE(std::string(e.what()).find("fuzz.gdm"), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(accepted + refused, 3000);
  std::printf("fuzz: %d refused, %d accepted\n", refused, accepted);
}
