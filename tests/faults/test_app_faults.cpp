// Faults at the application level: kill -9 at random moments of a review session that saves
// (:w), retrains (:retrain) and goes back (:model revert), after which dataset.json and the labels
// are whole; a full disk (a small tmpfs) during `train` and `gaze estimate`; and caches that are
// truncated or foreign, which are ignored and rebuilt.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <thread>

#include "app/tui/controller.hpp"
#include "core/drive/dataset.hpp"
#include "core/gaze/gaze_cache.hpp"
#include "core/infer/result_cache.hpp"
#include "core/labels/label_store.hpp"
#include "tests/support/cli.hpp"
#include "tests/support/temp_dir.hpp"
#include "tests/support/time_scale.hpp"
#include "tools/fixture_drive.hpp"

using namespace gd;
namespace fs = std::filesystem;

namespace {

using test::gazedrop;
using test::q;

// A dataset of one fixture drive and a trained model, made once and copied for each round.
const fs::path& template_dataset() {
  static test::TempDir dir;
  static bool made = false;
  if (!made) {
    fixture::write_fixture_drive(dir / "T1_01");
    test::write_text(dir / "dataset.json", R"({"format":"gazedrop-dataset/1","seen":["T1"],"unseen":[]})");
    auto t = gazedrop("train " + q(dir.path()) + " --epochs 1 --batch 16 --out " + q(dir / "models" / "m.gdm"));
    EXPECT_EQ(t.exit_code, 0) << t.err;
    test::write_text(dir / "dataset.json",
                     R"({"format":"gazedrop-dataset/1","seen":["T1"],"unseen":[],"model":"models/m.gdm"})");
    made = true;
  }
  return dir.path();
}

// Stands in for `gazedrop train` (copies the initial model into place as the real one does: a
// temporary file, then a rename) and `gazedrop eval` (prints MAEs), so that a retraining takes
// milliseconds and the kills land in every part of it.
fs::path fake_gazedrop(const fs::path& dir) {
  fs::path p = dir / "fake-gazedrop";
  test::write_text(p, R"(#!/bin/sh
if [ "$1" = train ]; then
  while [ $# -gt 0 ]; do case "$1" in --init) init=$2;; --out) out=$2;; esac; shift; done
  cp "$init" "$out.part" && mv "$out.part" "$out"; exit $?
fi
echo '{"seen":{"mae_deg":1.5},"unseen":{"mae_deg":2.5}}'
)");
  ::chmod(p.c_str(), 0755);
  return p;
}

// The child: a reviewer who edits, saves, retrains (accepting or rejecting the new model) and
// reverts in a loop until killed.
[[noreturn]] void reviewer(const fs::path& ds, const fs::path& exe, unsigned seed) {
  Problems p;
  app::ReviewSession session = app::ReviewSession::open({ds}, p, {false});
  ui::AppState state;
  app::Controller ctl(session, state, ui::Keymap::defaults());
  if (!ctl.load_model(session.model_path())) _exit(3);
  ctl.set_executable(exe);
  std::mt19937 rng(seed);
  auto keys = [&](const std::string& s) {
    for (char c : s) ctl.on_key(c == '\n' ? '\r' : c);
  };
  while (true) {
    const int what = static_cast<int>(rng() % 3);
    keys("g" + std::to_string(1 + rng() % 30) + "li" + std::to_string(1 + rng() % 5) + "lo");
    if (what == 0) keys(":w\n");
    if (what == 1) {
      keys(":retrain epochs=1\n");
      for (int i = 0; i < 500 && ctl.retrain_job(); ++i) {
        ctl.poll_jobs();
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
      }
      keys(rng() % 4 == 0 ? ":model reject\n" : ":model accept\n");  // reject deletes the new file
    }
    if (what == 2) keys(":model revert\n");
  }
}

TEST(AppFaults, KillDuringSaveRetrainAndRevertLeavesWholeFiles) {
  const fs::path& tmpl = template_dataset();
  ASSERT_TRUE(fs::exists(tmpl / "models" / "m.gdm"));
  std::mt19937 timing(777);
  int retrained_seen = 0, history_seen = 0;
  const int rounds = 40;
  for (int round = 0; round < rounds; ++round) {
    test::TempDir tmp;
    const fs::path ds = tmp / "ds";
    fs::copy(tmpl, ds, fs::copy_options::recursive);
    const fs::path exe = fake_gazedrop(tmp.path());
    pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) reviewer(ds, exe, 100u + static_cast<unsigned>(round));
    // The kill moment scales with the build: the sanitized reviewer takes several times as long to
    // reach a retraining, and the rounds must still land in the middle of one.
    std::this_thread::sleep_for(std::chrono::duration<double>(test::budget((50 + timing() % 600) / 1000.0)));
    ::kill(child, SIGKILL);
    int status = 0;
    ::waitpid(child, &status, 0);
    ASSERT_TRUE(WIFSIGNALED(status)) << "the reviewer ended by itself in round " << round << " (status " << status
                                     << ")";

    // dataset.json: whole, and naming a model file that is whole.
    Problems p;
    Dataset d = Dataset::open(ds, p);
    ASSERT_FALSE(p.has_errors()) << "round " << round << ": " << p.str();
    ASSERT_TRUE(d.model_path()) << "round " << round << ": dataset.json lost its model";
    EXPECT_EQ(test::read_text(*d.model_path()), test::read_text(tmpl / "models" / "m.gdm"))
        << "round " << round << ": the current model " << *d.model_path() << " is not whole";
    retrained_seen += d.meta().model != "models/m.gdm";
    history_seen += d.meta().extra.contains("model_history");
    // The labels: labels.json parses (when saved) and the drive opens for editing with its journal.
    if (fs::exists(ds / "T1_01" / "labels.json")) {
      EXPECT_FALSE(nlohmann::json::parse(test::read_text(ds / "T1_01" / "labels.json"), nullptr, false).is_discarded())
          << "round " << round;
    }
    Problems lp;
    Drive drive = Drive::open(ds / "T1_01", lp);
    // A child the reviewer was starting when it was killed (posix_spawn, between its clone and its
    // exec) still holds the lock's file until its exec closes it: a few milliseconds, more on a
    // busy machine. The lock must be free once it has.
    std::optional<LabelStore> labels;
    for (const auto t0 = std::chrono::steady_clock::now(); !labels;) {
      try {
        labels.emplace(LabelStore::open_for_edit(drive, lp, {false}));
      } catch (const InputError& e) {
        const bool held = std::string(e.what()).find("being edited by another gazedrop") != std::string::npos;
        if (!held || std::chrono::steady_clock::now() - t0 > std::chrono::duration<double>(test::budget(2.0))) throw;
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
    }
    EXPECT_FALSE(lp.has_errors()) << "round " << round << ": " << lp.str();
  }
  // The kills landed in the middle of things: some rounds had retrained, some had a history.
  EXPECT_GT(retrained_seen + history_seen, 0);
  RecordProperty("rounds_with_a_retrained_model", std::to_string(retrained_seen));
}

// A tmpfs of `size` mounted for the test (skipped where mounting is not allowed), filled up to
// `leave` bytes free by a filler file.
struct SmallDisk {
  fs::path dir;
  bool mounted = false;
  SmallDisk(const fs::path& d, const std::string& size) : dir(d) {
    fs::create_directories(dir);
    mounted = test::run("mount -t tmpfs -o size=" + size + " tmpfs " + q(dir)).exit_code == 0;
  }
  ~SmallDisk() {
    if (mounted) test::run("umount " + q(dir));
  }
  void fill() {
    std::FILE* f = std::fopen((dir / "filler").c_str(), "wb");
    ASSERT_NE(f, nullptr);
    std::vector<char> block(4096, 0);
    while (std::fwrite(block.data(), 1, block.size(), f) == block.size() && std::fflush(f) == 0) {
    }
    std::fclose(f);
  }
};

TEST(AppFaults, FullDiskDuringTrainKeepsThePreviousModel) {
  const fs::path& tmpl = template_dataset();
  test::TempDir tmp;
  SmallDisk disk(tmp / "disk", "4m");
  if (!disk.mounted) GTEST_SKIP() << "cannot mount a small tmpfs here (needs root)";
  fs::copy_file(tmpl / "models" / "m.gdm", disk.dir / "m.gdm");
  const std::string before = test::read_text(disk.dir / "m.gdm");
  disk.fill();
  auto r = gazedrop("train " + q(tmpl) + " --epochs 1 --batch 16 --force --out " + q(disk.dir / "m.gdm"));
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("No space left on device"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find((disk.dir / "").string()), std::string::npos) << "the message names no file: " << r.err;
  EXPECT_EQ(test::read_text(disk.dir / "m.gdm"), before) << "the previous model was damaged";
  for (const auto& e : fs::directory_iterator(disk.dir))
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << "left behind: " << e.path();
}

TEST(AppFaults, FullDiskDuringGazeEstimateLeavesNoHalfCache) {
  test::TempDir tmp;
  SmallDisk disk(tmp / "disk", "8m");
  if (!disk.mounted) GTEST_SKIP() << "cannot mount a small tmpfs here (needs root)";
  fixture::FixtureOptions o;
  o.frames = 200;
  fixture::write_fixture_drive(disk.dir / "T1_01", o);
  disk.fill();
  const fs::path gaze_model = fs::path(GAZEDROP_SOURCE_DIR) / "sample_data" / "models" / "gaze.gdm";
  auto r = gazedrop("gaze estimate " + q(disk.dir / "T1_01") + " --model " + q(gaze_model));
  EXPECT_EQ(r.exit_code, 1) << "a cache that could not be written is an error\n" << r.err;
  EXPECT_NE(r.err.find("No space left on device"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find((disk.dir / "T1_01" / ".gazedrop").string() + "/estimated-gaze-"), std::string::npos)
      << "the message names the cache file\n"
      << r.err;
  // Whatever is in the cache folder is a whole cache or nothing: no temporary file, no half cache.
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(disk.dir / "T1_01" / ".gazedrop", ec))
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << "left behind: " << e.path();
  Problems p;
  Drive drive = Drive::open(disk.dir / "T1_01", p);
  std::string why;
  EXPECT_FALSE(read_newest_estimated_gaze_cache(drive, &why)) << "a cache was written on a full disk";
  // With room again, the cache is made and read whole.
  fs::remove(disk.dir / "filler");
  auto again = gazedrop("gaze estimate " + q(disk.dir / "T1_01") + " --model " + q(gaze_model));
  EXPECT_EQ(again.exit_code, 0) << again.err;
  EXPECT_TRUE(read_newest_estimated_gaze_cache(drive, &why)) << why << "\n" << again.err;
}

// OpenCV's video writer reports no failed write: a video that did not fit is found by reading it
// back, and nothing is left (it used to keep 22 of 240 frames and exit 0).
TEST(AppFaults, FullDiskDuringVideoExportLeavesNothingAndFails) {
  test::TempDir tmp;
  SmallDisk disk(tmp / "disk", "2m");
  if (!disk.mounted) GTEST_SKIP() << "cannot mount a small tmpfs here (needs root)";
  fixture::FixtureOptions o;
  o.frames = 80;
  fixture::write_fixture_drive(tmp / "T1_01", o);
  auto r = gazedrop("export " + q(tmp / "T1_01") + " --what video --no-model --out " + q(disk.dir / "ex"));
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_NE(r.err.find("write failed"), std::string::npos) << r.err;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(disk.dir / "ex", ec)) ADD_FAILURE() << "left behind: " << e.path();
  // With room, the same export is whole.
  auto ok = gazedrop("export " + q(tmp / "T1_01") + " --what video --no-model --out " + q(tmp / "ex"));
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
}

// import video copies the video into the drive (across file systems no hard link is possible): a
// copy that does not fit leaves neither a partial video nor the drive's folder.
TEST(AppFaults, FullDiskDuringImportVideoLeavesNothing) {
  test::TempDir tmp;
  SmallDisk disk(tmp / "disk", "1m");
  if (!disk.mounted) GTEST_SKIP() << "cannot mount a small tmpfs here (needs root)";
  fixture::FixtureOptions o;
  o.frames = 60;
  fixture::write_fixture_drive(tmp / "T1_01", o);
  ASSERT_EQ(gazedrop("export " + q(tmp / "T1_01") + " --what video --no-model --out " + q(tmp / "v")).exit_code, 0);
  fs::path video;
  for (const auto& e : fs::directory_iterator(tmp / "v")) video = e.path();
  ASSERT_GT(fs::file_size(video), 1u << 20) << "the video must not fit the disk";
  auto r = gazedrop("import video " + q(video) + " --out " + q(disk.dir / "D"));
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_NE(r.err.find((disk.dir / "D" / "video.avi").string()), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(disk.dir / "D")) << "a partial drive was left";
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(disk.dir, ec)) ADD_FAILURE() << "left behind: " << e.path();
}

TEST(AppFaults, TruncatedOrForeignEstimatedGazeCacheIsIgnoredAndRebuilt) {
  test::TempDir tmp;
  fixture::FixtureOptions o;
  o.frames = 20;
  fixture::write_fixture_drive(tmp / "T1_01", o);
  const fs::path gaze_model = fs::path(GAZEDROP_SOURCE_DIR) / "sample_data" / "models" / "gaze.gdm";
  ASSERT_EQ(gazedrop("gaze estimate " + q(tmp / "T1_01") + " --model " + q(gaze_model)).exit_code, 0);
  fs::path cache;
  for (const auto& e : fs::directory_iterator(tmp / "T1_01" / ".gazedrop")) cache = e.path();
  ASSERT_FALSE(cache.empty());
  const std::string whole = test::read_text(cache);
  Problems p;
  Drive drive = Drive::open(tmp / "T1_01", p);
  for (const std::string& bad :
       {whole.substr(0, whole.size() / 2), std::string(whole.size(), 'x'), std::string("GDPRED01") + whole.substr(8)}) {
    test::write_text(cache, bad);
    std::string why;
    EXPECT_FALSE(read_newest_estimated_gaze_cache(drive, &why)) << "a damaged cache was used";
    EXPECT_NE(why.find("ignored"), std::string::npos) << why;
    auto r = gazedrop("gaze estimate " + q(tmp / "T1_01") + " --model " + q(gaze_model));
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(test::read_text(cache), whole) << "the damaged cache was not rebuilt: " << r.err;
  }
}

TEST(AppFaults, TruncatedOrForeignPredictionCacheIsIgnoredAndRebuilt) {
  const fs::path& tmpl = template_dataset();
  test::TempDir tmp;
  const fs::path ds = tmp / "ds";
  fs::copy(tmpl, ds, fs::copy_options::recursive);
  auto fill = [&] {
    Problems p;
    app::ReviewSession session = app::ReviewSession::open({ds}, p, {false});
    ui::AppState state;
    app::Controller ctl(session, state, ui::Keymap::defaults());
    EXPECT_TRUE(ctl.load_model(session.model_path())) << state.message;
    long known_at_open = 0;
    for (const auto& r : state.drives[0].results) known_at_open += !std::isnan(r.mc_var);
    for (int i = 0; i < 3000; ++i) {
      ctl.poll_jobs();
      bool all = true;
      for (const auto& r : state.drives[0].results) all = all && !std::isnan(r.mc_var);
      if (all && state.jobs.empty()) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return known_at_open;
  };
  fill();
  fs::path cache;
  for (const auto& e : fs::directory_iterator(ds / "T1_01" / ".gazedrop"))
    if (e.path().filename().string().rfind("predictions-", 0) == 0) cache = e.path();
  ASSERT_FALSE(cache.empty());
  const std::string whole = test::read_text(cache);
  EXPECT_EQ(fill(), 40) << "a whole cache is shown at once";
  for (const std::string& bad : {whole.substr(0, whole.size() - 7), std::string(whole.size(), '\0'),
                                 whole.substr(0, 8) + std::string(16, 'f') + whole.substr(24)}) {
    test::write_text(cache, bad);
    EXPECT_EQ(fill(), 0) << "a damaged cache was used";
    EXPECT_EQ(test::read_text(cache), whole) << "the damaged cache was not rebuilt";
  }
}

}  // namespace
