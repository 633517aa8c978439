// The gaze network's training and its estimates cache: training on a tiny fixture lowers the L1 of the
// generator on its training frames and writes a model that loads and computes what the trained network
// computed; the cache of a drive's estimated maps round-trips, is keyed by the gaze model's identity (a
// different model does not read it), is refused when stale or damaged with a reason; estimated sources
// read the cache, else run the model, and never write into the drive.
#include <gtest/gtest.h>

#include <cmath>

#include "core/gaze/estimated_gaze.hpp"
#include "core/gaze/gaze_cache.hpp"
#include "core/gaze/saliency_metrics.hpp"
#include "core/infer/estimate_drive.hpp"
#include "core/nn/gaze_model.hpp"
#include "core/train/gaze_trainer.hpp"
#include "core/util/fs.hpp"
#include "core/util/hash.hpp"
#include "tests/support/temp_dir.hpp"
#include "tests/support/tiny_gaze_net.hpp"
#include "tools/fixture_drive.hpp"

using namespace gd;
namespace fs = std::filesystem;

namespace {

// Mean |G(x) - target| over the training frames, inputs without augmentation, dropout off.
double train_l1(nn::GazeGenerator& g, const GazeTrainingData& data) {
  const nn::GazeNetConfig& c = data.config();
  const std::size_t per = static_cast<std::size_t>(c.width) * c.height;
  nn::FloatBuffer buf;
  double sum = 0;
  for (std::size_t f : data.train()) {
    nn::Tensor x = buf.tensor(g.input_shape(1));
    nn::normalise_pixels(data.set().frames().image(f), per, data.set().frames().spec(), x.data);
    nn::ConstTensor y = g.predict(x);
    const std::uint8_t* t = data.target(f);
    for (std::size_t k = 0; k < per; ++k) sum += std::abs(y.data[k] - t[k] / 255.0);
  }
  return sum / static_cast<double>(data.train().size() * per);
}

struct GazeTrainerTest : ::testing::Test {
  test::TempDir tmp;
  fs::path ds = tmp / "ds";
  void SetUp() override {
    fixture::write_fixture_dataset(ds, {}, 2);  // 40 frames each
  }
  GazeTrainingData data() {
    Problems p;
    return GazeTrainingData::open(ds, test::tiny_gaze_config(), {}, p, nullptr, nullptr, 1);
  }
};

TEST_F(GazeTrainerTest, L1TrainingLowersL1AndWritesALoadableModel) {
  GazeTrainingData d = data();
  // One seen drive: its last 15% validates; frames without gaze in their window have no target.
  EXPECT_GT(d.train().size(), 20u);
  EXPECT_GT(d.val().size(), 0u);
  GazeTrainOptions o;
  o.config = test::tiny_gaze_config();
  o.epochs = 10;
  o.batch = 8;
  o.gan = false;
  o.learning_rate = 2e-3f;
  o.lr_decay = false;
  o.threads = 1;
  o.out = tmp / "g.gdm";
  nn::ThreadPool pool(1);
  nn::GazeGenerator initial(pool, o.config, o.seed);  // the trainer's starting point (same seed)
  const double before = train_l1(initial, d);
  int epoch_ends = 0;
  GazeTrainResult r = train_gaze_network(d, o, [&](const GazeTrainProgress& p) { epoch_ends += p.epoch_end; });
  EXPECT_EQ(epoch_ends, 10);
  ASSERT_TRUE(r.saved);
  EXPECT_EQ(r.epochs_run, 10);
  EXPECT_GE(r.best_epoch, 1);
  EXPECT_TRUE(std::isfinite(r.best_val_kl));
  EXPECT_LE(r.best_val_kl, r.initial_val_kl);
  nn::GazeModel m = nn::load_gaze_model(o.out, pool);
  EXPECT_EQ(m.info.config.widths, o.config.widths);  // (the discriminator is not stored)
  EXPECT_EQ(m.info.config.width, 64);
  EXPECT_EQ(m.info.metrics["best_epoch"], r.best_epoch);
  EXPECT_NEAR(m.info.metrics["val_kl"].get<double>(), r.best_val_kl, 1e-12);
  const double after = train_l1(*m.generator, d);
  EXPECT_LT(after, 0.5 * before) << "before " << before << " after " << after;
  // The stored network is the one validated: its validation KL is the one reported.
  EXPECT_NEAR(validate_gaze(*m.generator, d, d.val()).kl, r.best_val_kl, 1e-9);
}

TEST_F(GazeTrainerTest, GanTrainingRunsAndACancelWritesNothing) {
  GazeTrainingData d = data();
  GazeTrainOptions o;
  o.config = test::tiny_gaze_config();
  o.epochs = 1;
  o.batch = 8;
  o.threads = 1;
  o.out = tmp / "gan.gdm";
  GazeTrainResult r = train_gaze_network(d, o, nullptr);
  ASSERT_TRUE(r.saved);
  nn::ThreadPool pool(1);
  EXPECT_EQ(nn::load_gaze_model(o.out, pool).info.training["gan"], true);
  std::atomic<bool> cancel{true};
  o.out = tmp / "cancelled.gdm";
  GazeTrainResult c = train_gaze_network(d, o, nullptr, &cancel);
  EXPECT_TRUE(c.interrupted);
  EXPECT_FALSE(c.saved);
  EXPECT_FALSE(fs::exists(o.out));
}

// A model with the tiny configuration and its initial weights (seed), saved.
fs::path save_model(const fs::path& path, std::uint64_t seed) {
  nn::ThreadPool pool(1);
  nn::GazeGenerator g(pool, test::tiny_gaze_config(), seed);
  nn::GazeModelInfo info;
  info.config = test::tiny_gaze_config();
  info.input = nn::gaze_input_spec(info.config);
  nn::save_gaze_model(path, info, g);
  return path;
}

TEST_F(GazeTrainerTest, CacheRoundTripsAndIsKeyedByTheModel) {
  Problems p;
  Drive drive = Drive::open(ds / "T1_01", p);
  const fs::path a = save_model(tmp / "a.gdm", 1), b = save_model(tmp / "b.gdm", 2);
  nn::GazeEstimator est(a, 1, 8);
  EXPECT_EQ(est.identity(), content_identity(read_file(a)));
  EstimatedGazeMaps maps = estimate_drive_gaze(drive, est, p);
  ASSERT_EQ(maps.count(), 40);
  ASSERT_TRUE(write_estimated_gaze_cache(drive, maps));
  auto back = read_estimated_gaze_cache(drive, est.identity());
  ASSERT_TRUE(back);
  EXPECT_EQ(back->values, maps.values);
  // The cached map is the estimator's output to bfloat16 precision (relative 2^-8), small tails
  // included: the KL against the real map, which takes log(Q / P), is the same from the cache.
  cv::Mat direct = est.estimate(*drive.image(7)), from_cache = back->map(7);
  for (int y = 0; y < direct.rows; ++y)
    for (int x = 0; x < direct.cols; ++x)
      ASSERT_LE(std::abs(direct.at<float>(y, x) - from_cache.at<float>(y, x)), 4e-3f * direct.at<float>(y, x))
          << x << "," << y;
  for (long f : {7L, 20L, 33L}) {
    RealGaze real = real_gaze_map(drive, f, 64, 32);
    ASSERT_FALSE(real.map.empty()) << f;
    const double kl_direct = *kl_divergence(real.map, est.estimate(*drive.image(f))).value;
    EXPECT_NEAR(*kl_divergence(real.map, back->map(f)).value, kl_direct, 5e-3) << f;
  }
  // Another model's identity finds no cache.
  std::string why;
  EXPECT_FALSE(read_estimated_gaze_cache(drive, nn::gaze_model_identity(b), &why));
  EXPECT_NE(why.find("no estimated maps cached for this gaze model"), std::string::npos) << why;
  // open_estimated_gaze: with model a, the cache; with model b, the model run on demand.
  auto cached = open_estimated_gaze(drive, a);
  EXPECT_NE(cached->description().find("cached"), std::string::npos) << cached->description();
  EXPECT_EQ(cv::norm(*cached->map(7), back->map(7), cv::NORM_INF), 0.0);
  auto computed = open_estimated_gaze(drive, b);
  EXPECT_NE(computed->description().find("computed on demand"), std::string::npos) << computed->description();
  nn::GazeEstimator est_b(b, 1, 8);
  EXPECT_LE(cv::norm(*computed->map(7), est_b.estimate(*drive.image(7)), cv::NORM_INF), 1e-6);
  EXPECT_GT(cv::norm(*computed->map(7), direct, cv::NORM_INF), 1e-4);  // two different networks
  // The dataset names no gaze model here: estimated_gaze_identity takes the newest cache's.
  EXPECT_EQ(estimated_gaze_identity(drive, std::nullopt), est.identity());
  EXPECT_EQ(estimated_gaze_identity(drive, b), nn::gaze_model_identity(b));
}

TEST_F(GazeTrainerTest, CachedMapsKeepSmallTailsSoTheKlIsUnchanged) {
  // A sharp estimate (a Gaussian of sigma 3 px at 64 x 32: 1e-6 at 16 px from its peak) compared with a
  // real map elsewhere: the KL is dominated by the tail values, which the cache must keep.
  Problems p;
  Drive drive = Drive::open(ds / "T1_01", p);
  EstimatedGazeMaps maps("id", "m.gdm", drive, 64, 32);
  cv::Mat est(32, 64, CV_32F), real(32, 64, CV_32F);
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 64; ++x) {
      est.at<float>(y, x) = std::exp(-((x - 20.0f) * (x - 20.0f) + (y - 12.0f) * (y - 12.0f)) / (2 * 9.0f));
      real.at<float>(y, x) = std::exp(-((x - 30.0f) * (x - 30.0f) + (y - 14.0f) * (y - 14.0f)) / (2 * 16.0f));
    }
  maps.set(4, est);
  cv::Mat back = maps.map(4);
  const double kl = *kl_divergence(real, est).value;
  EXPECT_NEAR(*kl_divergence(real, back).value, kl, 5e-3);
  EXPECT_GT(back.at<float>(12, 50), 0.0f);  // 30 px away: ~2e-22, kept (8 bits or half floats make it 0)
  EXPECT_NEAR(back.at<float>(12, 50) / est.at<float>(12, 50), 1.0, 2e-3);
  EXPECT_FALSE(maps.has(3));
  EXPECT_TRUE(maps.map(3).empty());
}

TEST_F(GazeTrainerTest, DamagedOrStaleCachesAreIgnoredWithAReason) {
  Problems p;
  Drive drive = Drive::open(ds / "T1_01", p);
  const fs::path a = save_model(tmp / "a.gdm", 1);
  nn::GazeEstimator est(a, 1, 8);
  ASSERT_TRUE(write_estimated_gaze_cache(drive, estimate_drive_gaze(drive, est, p)));
  const fs::path cache = estimated_gaze_cache_path(drive.path(), est.identity());
  std::string bytes = read_file(cache);
  std::string why;
  // One flipped byte in the maps: the CRC fails.
  std::string damaged = bytes;
  damaged[damaged.size() / 2] ^= 0x40;
  atomic_write_file(cache, damaged);
  EXPECT_FALSE(read_estimated_gaze_cache(drive, est.identity(), &why));
  EXPECT_NE(why.find(cache.string()), std::string::npos) << why;
  EXPECT_NE(why.find("ignored"), std::string::npos) << why;
  auto source = open_estimated_gaze(drive, a);  // falls back to running the model
  EXPECT_TRUE(source->available());
  EXPECT_TRUE(source->map(3));
  // Truncated, and empty.
  for (std::size_t keep : {bytes.size() - 7, std::size_t{5}, std::size_t{0}}) {
    atomic_write_file(cache, bytes.substr(0, keep));
    why.clear();
    EXPECT_FALSE(read_estimated_gaze_cache(drive, est.identity(), &why)) << keep;
    EXPECT_FALSE(why.empty());
    EXPECT_FALSE(read_newest_estimated_gaze_cache(drive));
  }
  // Intact again, but the drive changed (a frame's steering): stale.
  atomic_write_file(cache, bytes);
  ASSERT_TRUE(read_estimated_gaze_cache(drive, est.identity()));
  std::string csv = test::read_text(drive.path() / "frames.csv");
  const auto row = csv.find("\n5,");
  ASSERT_NE(row, std::string::npos);
  const auto steering = csv.find(',', csv.find(',', row + 1) + 1) + 1;  // after the frame and t fields
  csv.replace(steering, csv.find(',', steering) - steering, "7.25");
  test::write_text(drive.path() / "frames.csv", csv);
  Drive changed = Drive::open(drive.path(), p);
  why.clear();
  EXPECT_FALSE(read_estimated_gaze_cache(changed, est.identity(), &why));
  EXPECT_NE(why.find("stale"), std::string::npos) << why;
}

TEST_F(GazeTrainerTest, DrivesShareOneGazeModelReadOnce) {
  Problems p;
  Drive d1 = Drive::open(ds / "T1_01", p), d3 = Drive::open(ds / "T3_01", p);
  const fs::path a = save_model(tmp / "a.gdm", 1);
  auto shared = std::make_shared<SharedGazeModel>(a);
  ASSERT_TRUE(shared->identity());
  EXPECT_EQ(*shared->identity(), nn::gaze_model_identity(a));
  auto s1 = open_estimated_gaze(d1, shared), s3 = open_estimated_gaze(d3, shared);
  ASSERT_TRUE(s1->available() && s3->available()) << s1->description();
  // One estimator for both drives (the shared model's, plus one reference in each source).
  EXPECT_EQ(shared->estimator().use_count(), 4);
  // The maps are those of a source with a model of its own.
  auto own = open_estimated_gaze(d3, a);
  EXPECT_EQ(cv::norm(*s3->map(5), *own->map(5), cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(*s1->map(5), *open_estimated_gaze(d1, a)->map(5), cv::NORM_INF), 0.0);
}

TEST_F(GazeTrainerTest, DamagedGazeModelsGiveAReasonNotACrash) {
  Problems p;
  Drive drive = Drive::open(ds / "T1_01", p);
  const fs::path a = save_model(tmp / "a.gdm", 1);
  std::string bytes = read_file(a);
  bytes[bytes.size() / 3] ^= 0x01;
  test::write_text(tmp / "bad.gdm", bytes);
  auto source = open_estimated_gaze(drive, tmp / "bad.gdm");
  EXPECT_FALSE(source->available());
  EXPECT_NE(source->description().find("gaze model not usable"), std::string::npos) << source->description();
  EXPECT_NE(source->description().find("bad.gdm"), std::string::npos) << source->description();
  try {
    nn::GazeEstimator e(tmp / "bad.gdm");
    FAIL() << "a damaged gaze model loaded";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("crc32"), std::string::npos) << e.what();
  }
  // A driving-model-sized missing file.
  auto missing = open_estimated_gaze(drive, tmp / "none.gdm");
  EXPECT_FALSE(missing->available());
}

}  // namespace
