// The gaze network's commands as a script runs them: `gaze train` writes a gaze model, `gaze estimate`
// caches every drive's maps keyed by the model (reused, remade for another model), `gaze eval` fills the
// estimated rows from the cache or from the dataset's gaze model without writing anything, `train
// --variant estimated` and `eval` of that model work, and damaged gaze models are refused with the check.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "core/util/fs.hpp"
#include "core/util/hash.hpp"
#include "tests/support/cli.hpp"
#include "tests/support/temp_dir.hpp"
#include "tools/fixture_drive.hpp"

using namespace gd;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using test::gazedrop;
using test::q;

const std::string kTiny = " --size 64x32 --widths 4,6,8,8,8 --batch 8 --threads 1 ";

std::vector<std::string> cache_files(const fs::path& drive) {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(drive / ".gazedrop", ec))
    if (e.path().filename().string().rfind("estimated-gaze-", 0) == 0) out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

struct CliGazeNet : ::testing::Test {
  test::TempDir tmp;
  fs::path ds = tmp / "ds";
  void SetUp() override {
    fixture::write_fixture_dataset(ds, {}, 2);  // 40 frames each
  }
  fs::path train(const std::string& name, const std::string& extra = "") {
    const fs::path out = tmp / name;
    auto r = gazedrop("gaze train " + q(ds) + " --out " + q(out) + kTiny + "--epochs 2 --json " + extra);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return out;
  }
};

TEST_F(CliGazeNet, TrainEstimateReuseAndAnotherModel) {
  const fs::path out = tmp / "g.gdm";
  auto t = gazedrop("gaze train " + q(ds) + " --out " + q(out) + kTiny + "--epochs 2 --gan off --json");
  ASSERT_EQ(t.exit_code, 0) << t.err;
  json j = json::parse(t.out);
  EXPECT_EQ(j["saved"], true);
  EXPECT_EQ(j["gan"], false);
  EXPECT_EQ(j["epochs_run"], 2);
  EXPECT_GT(j["train_frames"].get<long>(), 20);
  EXPECT_TRUE(j["val_kl"].is_number());
  EXPECT_NE(t.err.find("epoch  2/2"), std::string::npos) << t.err;
  EXPECT_TRUE(fs::is_regular_file(out));
  // An existing output is kept without --force.
  auto again = gazedrop("gaze train " + q(ds) + " --out " + q(out) + kTiny + "--epochs 1");
  EXPECT_EQ(again.exit_code, 1);
  EXPECT_NE(again.err.find("exists already"), std::string::npos) << again.err;

  auto e = gazedrop("gaze estimate " + q(ds) + " --model " + q(out) + " --json");
  ASSERT_EQ(e.exit_code, 0) << e.err;
  json ej = json::parse(e.out);
  EXPECT_EQ(ej["frames_estimated"], 80);
  EXPECT_EQ(ej["identity"], content_identity(read_file(out)));
  for (const auto& d : ej["drives"]) EXPECT_EQ(d["status"], "estimated") << d.dump();
  const auto first = cache_files(ds / "T1_01");
  ASSERT_EQ(first.size(), 1u);
  EXPECT_NE(first[0].find(ej["identity"].get<std::string>()), std::string::npos);
  // Run again: the caches are valid for this model and reused.
  auto reuse = gazedrop("gaze estimate " + q(ds) + " --model " + q(out) + " --json");
  ASSERT_EQ(reuse.exit_code, 0) << reuse.err;
  const json rj = json::parse(reuse.out);  // named: a range-for over a temporary's member dangles
  ASSERT_EQ(rj["drives"].size(), 2u);
  for (const auto& d : rj["drives"]) EXPECT_EQ(d["status"], "up to date") << d.dump();
  // Another model (another seed): its own cache beside the first.
  const fs::path other = train("g2.gdm", "--gan off --seed 2");
  auto e2 = gazedrop("gaze estimate " + q(ds) + " --model " + q(other) + " --json");
  ASSERT_EQ(e2.exit_code, 0) << e2.err;
  const json e2j = json::parse(e2.out);
  ASSERT_EQ(e2j["drives"].size(), 2u);
  for (const auto& d : e2j["drives"]) EXPECT_EQ(d["status"], "estimated") << d.dump();
  EXPECT_EQ(cache_files(ds / "T1_01").size(), 2u);
}

TEST_F(CliGazeNet, GazeEvalFillsTheEstimatedRowsFromTheCacheOrTheDatasetModel) {
  const fs::path model = train("g.gdm", "--gan on");
  // No cache and no gaze model: the estimated rows are empty.
  auto none = gazedrop("gaze eval --json " + q(ds));
  ASSERT_EQ(none.exit_code, 0) << none.err;
  EXPECT_TRUE(json::parse(none.out)["seen"]["estimated"]["kl"].is_null());
  // The dataset names the gaze model: computed on demand, nothing written.
  fs::create_directories(ds / "models");
  fs::copy_file(model, ds / "models" / "gaze.gdm");
  test::write_text(ds / "dataset.json",
                   R"({"format":"gazedrop-dataset/1","seen":["T1"],"unseen":["T3"],"gaze_model":"models/gaze.gdm"})");
  auto computed = gazedrop("gaze eval --json " + q(ds));
  ASSERT_EQ(computed.exit_code, 0) << computed.err;
  json c = json::parse(computed.out);
  for (const char* split : {"seen", "unseen"}) {
    EXPECT_GT(c[split]["estimated"]["frames"].get<long>(), 0) << split;
    EXPECT_TRUE(c[split]["estimated"]["kl"].is_number()) << split;
    EXPECT_TRUE(c[split]["estimated"]["cc"].is_number()) << split;
  }
  EXPECT_TRUE(c["tracks"]["T3"]["estimated"]["kl"].is_number());
  EXPECT_TRUE(cache_files(ds / "T1_01").empty());  // read-only: no cache written
  // With the cache: the same numbers to 8-bit rounding of the maps.
  ASSERT_EQ(gazedrop("gaze estimate " + q(ds) + " --model " + q(ds / "models" / "gaze.gdm")).exit_code, 0);
  auto cached = gazedrop("gaze eval --json " + q(ds));
  ASSERT_EQ(cached.exit_code, 0) << cached.err;
  json k = json::parse(cached.out);
  EXPECT_EQ(k["seen"]["estimated"]["frames"], c["seen"]["estimated"]["frames"]);
  EXPECT_NEAR(k["seen"]["estimated"]["cc"].get<double>(), c["seen"]["estimated"]["cc"].get<double>(), 0.02);
  bool from_cache = false;
  for (const auto& note : k["estimated_source"])
    from_cache |= note.get<std::string>().find("cached") != std::string::npos;
  EXPECT_TRUE(from_cache) << k["estimated_source"].dump();
}

TEST_F(CliGazeNet, TrainAndEvalTheEstimatedVariant) {
  // Without maps or a gaze model: refused, naming the command that makes them.
  auto refused = gazedrop("train " + q(ds) + " --variant estimated --epochs 1 --batch 16 --out " + q(tmp / "m.gdm"));
  EXPECT_EQ(refused.exit_code, 1);
  EXPECT_NE(refused.err.find("gazedrop gaze estimate"), std::string::npos) << refused.err;
  EXPECT_FALSE(fs::exists(tmp / "m.gdm"));
  const fs::path gaze = train("g.gdm", "--gan off");
  ASSERT_EQ(gazedrop("gaze estimate " + q(ds) + " --model " + q(gaze)).exit_code, 0);
  auto t = gazedrop("train " + q(ds) + " --variant estimated --epochs 2 --batch 16 --out " + q(tmp / "m.gdm"));
  ASSERT_EQ(t.exit_code, 0) << t.err;
  const std::string identity = content_identity(read_file(gaze));
  EXPECT_NE(t.err.find(identity), std::string::npos) << t.err;
  auto e = gazedrop("eval " + q(ds) + " --model " + q(tmp / "m.gdm") + " --json");
  ASSERT_EQ(e.exit_code, 0) << e.err;
  json j = json::parse(e.out);
  EXPECT_EQ(j["variant"], "estimated");
  EXPECT_EQ(j["test_gaze"], "estimated");
  EXPECT_EQ(j["gaze_model"], identity);
  EXPECT_TRUE(j["unseen"]["mae_deg"].is_number());
  EXPECT_EQ(j["unseen"]["no_gaze_frames"], 0);  // every frame had an estimated map
  // A real-trained model driven by estimated gaze, the maps computed from a named model (no cache of it).
  ASSERT_EQ(gazedrop("train " + q(ds) + " --variant real --epochs 1 --batch 16 --out " + q(tmp / "r.gdm")).exit_code,
            0);
  const fs::path other = train("g2.gdm", "--gan off --seed 3");
  auto x = gazedrop("eval " + q(ds) + " --model " + q(tmp / "r.gdm") + " --test-gaze estimated --gaze-model " +
                    q(other) + " --json");
  ASSERT_EQ(x.exit_code, 0) << x.err;
  EXPECT_NE(x.err.find("computing them from the model"), std::string::npos) << x.err;
  EXPECT_EQ(json::parse(x.out)["gaze_model"], content_identity(read_file(other)));
}

TEST_F(CliGazeNet, DamagedGazeModelsAreRefusedWithTheCheck) {
  const fs::path gaze = train("g.gdm", "--gan off");
  std::string bytes = read_file(gaze);
  bytes[bytes.size() / 2] ^= 0x10;
  test::write_text(tmp / "bad.gdm", bytes);
  auto e = gazedrop("gaze estimate " + q(ds) + " --model " + q(tmp / "bad.gdm"));
  EXPECT_EQ(e.exit_code, 1);
  EXPECT_NE(e.err.find(tmp.path().string() + "/bad.gdm"), std::string::npos) << e.err;
  EXPECT_NE(e.err.find("crc32"), std::string::npos) << e.err;
  EXPECT_TRUE(cache_files(ds / "T1_01").empty());
  test::write_text(tmp / "short.gdm", bytes.substr(0, 40));
  auto s = gazedrop("gaze estimate " + q(ds) + " --model " + q(tmp / "short.gdm"));
  EXPECT_EQ(s.exit_code, 1);
  EXPECT_NE(s.err.find("short.gdm"), std::string::npos) << s.err;
  // A driving model is not a gaze model.
  ASSERT_EQ(gazedrop("train " + q(ds) + " --epochs 1 --batch 16 --out " + q(tmp / "m.gdm")).exit_code, 0);
  auto k = gazedrop("gaze estimate " + q(ds) + " --model " + q(tmp / "m.gdm"));
  EXPECT_EQ(k.exit_code, 1);
  EXPECT_NE(k.err.find("kind"), std::string::npos) << k.err;
  auto t = gazedrop("train " + q(ds) + " --variant estimated --gaze-model " + q(tmp / "bad.gdm") +
                    " --epochs 1 --out " + q(tmp / "e.gdm"));
  EXPECT_EQ(t.exit_code, 1);
  EXPECT_NE(t.err.find("crc32"), std::string::npos) << t.err;
  // A damaged cache is ignored (estimated again), never a crash.
  ASSERT_EQ(gazedrop("gaze estimate " + q(ds) + " --model " + q(gaze)).exit_code, 0);
  const auto files = cache_files(ds / "T1_01");
  ASSERT_EQ(files.size(), 1u);
  const fs::path cache = ds / "T1_01" / ".gazedrop" / files[0];
  std::string c = read_file(cache);
  test::write_text(cache, c.substr(0, c.size() / 2));
  auto ev = gazedrop("gaze eval --json " + q(ds));
  EXPECT_EQ(ev.exit_code, 0) << ev.err;
  auto re = gazedrop("gaze estimate " + q(ds) + " --model " + q(gaze) + " --json");
  ASSERT_EQ(re.exit_code, 0) << re.err;
  EXPECT_EQ(json::parse(re.out)["drives"][0]["status"], "estimated");
}

}  // namespace
