#include "core/train/gaze_trainer.hpp"

#include <algorithm>
#include <cstring>
#include <random>
#include <thread>

#include "core/gaze/frame_gaze_stats.hpp"
#include "core/nn/adam.hpp"
#include "core/nn/check.hpp"
#include "core/nn/gaze_loss.hpp"
#include "core/util/clock.hpp"

namespace gd {

GazeTrainingData GazeTrainingData::open(const std::filesystem::path& path, const nn::GazeNetConfig& config,
                                        const GazeMapSettings& real, Problems& problems, const ProgressFn& progress,
                                        const std::atomic<bool>* cancel, int threads, const ShardPlan& shards) {
  GazeTrainingData d;
  d.config_ = config;
  d.real_ = real;
  TrainingSetOptions so;
  so.variant = nn::DropoutVariant::uniform;  // images only: the targets are made below at the output's size
  so.spec = nn::gaze_input_spec(config);
  so.threads = threads;
  so.test_frames = false;  // the unseen tracks test; they never train or validate
  so.shards = shards;
  d.set_ = TrainingSet::open(path, so, problems, progress, cancel);
  if (d.set_.cancelled()) return d;
  const PreparedFrames& frames = d.set_.frames();
  const std::size_t n = frames.size(), per = static_cast<std::size_t>(config.width) * config.height;
  // Real maps at the network's output size, exactly as the metrics make them (gaze_map.hpp).
  std::vector<cv::Mat> maps(n);
  std::atomic<std::size_t> next{0};
  std::vector<std::string> errors(n);
  auto work = [&] {
    for (std::size_t i; (i = next.fetch_add(1)) < n;) {
      const FrameRef& r = frames.refs()[i];
      try {
        maps[i] = real_gaze_map(d.set_.drive(r.drive), r.frame, config.width, config.height, real).map;
      } catch (const InputError& e) {
        errors[i] = e.problems().items().empty() ? e.what() : e.problems().items().front().str();
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  std::size_t train_count = 0;
  for (std::size_t i = 0; i < n; ++i) train_count += frames.refs()[i].split == SampleSplit::train && !maps[i].empty();
  d.targets_.assign(train_count * per, 0);
  d.target_slot_.assign(n, 0);
  d.val_maps_.resize(n);
  std::size_t slot = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!errors[i].empty()) {
      problems.warning("", 0, "", errors[i] + " (frame skipped)");
      continue;
    }
    if (maps[i].empty()) {
      ++d.without_gaze_;
      continue;
    }
    if (frames.refs()[i].split == SampleSplit::train) {
      double mx = 0;
      cv::minMaxLoc(maps[i], nullptr, &mx);
      cv::Mat u8;
      maps[i].convertTo(u8, CV_8U, mx > 0 ? 255.0 / mx : 0.0);
      std::memcpy(d.targets_.data() + slot * per, u8.ptr<std::uint8_t>(), per);
      d.target_slot_[i] = slot++;
      d.train_.push_back(i);
    } else {
      d.val_maps_[i] = maps[i];
      d.val_.push_back(i);
    }
  }
  return d;
}

const std::uint8_t* GazeTrainingData::target(std::size_t frame) const {
  const std::size_t per = static_cast<std::size_t>(config_.width) * config_.height;
  return targets_.data() + target_slot_[frame] * per;
}

const cv::Mat& GazeTrainingData::real_map(std::size_t frame) const { return val_maps_[frame]; }

std::array<double, 4> gaze_validation_sums(nn::GazeGenerator& generator, const GazeTrainingData& data,
                                           std::span<const std::size_t> frames) {
  std::array<double, 4> sums{};
  const nn::GazeNetConfig& c = data.config();
  const std::size_t per = static_cast<std::size_t>(c.width) * c.height;
  const PreparedFrames& prepared = data.set().frames();
  FrameGazeStatsSettings settings;
  settings.width = c.width;
  settings.height = c.height;
  settings.real = data.real_settings();
  FrameGazeStatsCalculator calc(settings);
  const int batch = 32;
  nn::FloatBuffer input;
  for (std::size_t at = 0; at < frames.size(); at += batch) {
    const int n = static_cast<int>(std::min<std::size_t>(batch, frames.size() - at));
    nn::Tensor x = input.tensor(generator.input_shape(n));
    for (int i = 0; i < n; ++i)
      nn::normalise_pixels(prepared.image(frames[at + static_cast<std::size_t>(i)]), per, prepared.spec(), x.sample(i));
    nn::ConstTensor y = generator.predict(x);
    for (int i = 0; i < n; ++i) {
      const cv::Mat est(c.height, c.width, CV_32F, const_cast<float*>(y.sample(i)));
      const FrameGazeStats s = calc.compare(data.real_map(frames[at + static_cast<std::size_t>(i)]), &est);
      sums[0] += s.vs_estimated->kl;
      sums[1] += s.vs_estimated->cc;
      sums[2] += s.vs_blob->kl;
      sums[3] += s.vs_blob->cc;
    }
  }
  return sums;
}

static GazeValidation validation_from_sums(const double* sums, long frames) {
  GazeValidation v;
  if (frames == 0) return v;
  const double m = static_cast<double>(frames);
  v.frames = frames;
  v.kl = sums[0] / m;
  v.cc = sums[1] / m;
  v.blob_kl = sums[2] / m;
  v.blob_cc = sums[3] / m;
  return v;
}

GazeValidation validate_gaze(nn::GazeGenerator& generator, const GazeTrainingData& data,
                             const std::vector<std::size_t>& frames) {
  if (frames.empty()) return {};
  const std::array<double, 4> sums = gaze_validation_sums(generator, data, frames);
  return validation_from_sums(sums.data(), static_cast<long>(frames.size()));
}

namespace {

// The frames whose index within their drive is a multiple of `stride` (whatever the shards).
std::vector<std::size_t> every_nth_frame(const GazeTrainingData& data, const std::vector<std::size_t>& frames,
                                         int stride) {
  if (stride <= 1) return frames;
  std::vector<std::size_t> out;
  const auto& refs = data.set().frames().refs();
  for (std::size_t i : frames)
    if (refs[i].frame % stride == 0) out.push_back(i);
  return out;
}

// Every shard's counts: train frames (with a target), validation frames, frames without gaze.
constexpr int kGazeCountColumns = 3;

struct GazeShards {
  Collective& comm;
  const ShardPlan& plan;
  std::vector<std::vector<std::size_t>> train, val;  // per local shard
  std::vector<long> train_sizes;                     // per shard
  long train_total = 0, val_total = 0, without_gaze = 0;

  GazeShards(Collective& c, const GazeTrainingData& data, int stride)
      : comm(c),
        plan(data.set().shards()),
        train(split_by_shard(data.set().frames(), every_nth_frame(data, data.train(), stride), plan)),
        val(split_by_shard(data.set().frames(), every_nth_frame(data, data.val(), stride), plan)) {
    std::vector<long> local(static_cast<std::size_t>(plan.local() * kGazeCountColumns), 0);
    for (int j = 0; j < plan.local(); ++j) {
      local[static_cast<std::size_t>(j * kGazeCountColumns)] =
          static_cast<long>(train[static_cast<std::size_t>(j)].size());
      local[static_cast<std::size_t>(j * kGazeCountColumns + 1)] =
          static_cast<long>(val[static_cast<std::size_t>(j)].size());
    }
    local[2] = data.frames_without_gaze();  // the rank's, on its first shard's row
    const std::vector<long> all = gather_counts(comm, plan, local, kGazeCountColumns);
    for (int s = 0; s < plan.shards; ++s) {
      train_sizes.push_back(all[static_cast<std::size_t>(s * kGazeCountColumns)]);
      train_total += train_sizes.back();
      val_total += all[static_cast<std::size_t>(s * kGazeCountColumns + 1)];
      without_gaze += all[static_cast<std::size_t>(s * kGazeCountColumns + 2)];
    }
  }

  // Every rank's validation sums, per shard and the shards along the tree.
  GazeValidation validate(nn::GazeGenerator& g, const GazeTrainingData& data) {
    if (val_total == 0) return {};
    const std::vector<double> sums = sum_over_shards(comm, plan, 4, [&](int j, double* out) {
      const auto& frames = val[static_cast<std::size_t>(j)];
      if (frames.empty()) return false;
      const std::array<double, 4> s = gaze_validation_sums(g, data, frames);
      std::copy(s.begin(), s.end(), out);
      return true;
    });
    return validation_from_sums(sums.data(), val_total);
  }
};

}  // namespace

// Each step: the generator's output on every local shard's share of the batch and the discriminator's
// gradient on it, exchanged and applied on every rank; then the generator's gradient (through the
// updated discriminator) likewise (shards.hpp).
GazeTrainResult train_gaze_network(const GazeTrainingData& data, const GazeTrainOptions& o,
                                   const GazeTrainProgressFn& progress, const std::atomic<bool>* cancel) {
  const double t0 = now_s();
  Collective& comm = o.collective ? *o.collective : single_process();
  GD_CHECK(data.set().shards().ranks == comm.size() && data.set().shards().rank == comm.rank(),
           "the gaze training data was prepared for another set of processes");
  GazeShards shards(comm, data, o.frame_stride);
  const ShardPlan& plan = shards.plan;
  GazeTrainResult result;
  result.out = o.out;
  result.train_frames = shards.train_total;
  result.val_frames = shards.val_total;
  result.frames_without_gaze = shards.without_gaze;
  if (shards.train_total == 0)
    throw InputError(data.set().path().string(), 0, "",
                     "expected training frames with gaze on the seen tracks, found none (" +
                         std::to_string(shards.without_gaze) + " frames without gaze)");
  bool stopped = false;  // agreed by every rank at an exchange
  auto asked_to_stop = [&] { return cancel && *cancel; };
  const nn::GazeNetConfig& c = data.config();
  const PreparedFrames& frames = data.set().frames();
  const std::size_t per = static_cast<std::size_t>(c.width) * c.height;

  nn::ThreadPool pool(o.threads);
  nn::GazeGenerator g(pool, c, o.seed);
  nn::PatchDiscriminator d(pool, c, o.seed + 1);
  nn::Adam opt_g(g.parameters(), {o.learning_rate, o.beta1}), opt_d(d.parameters(), {o.learning_rate, o.beta1});
  g.reserve(o.batch);

  nn::GazeModelInfo info;
  info.config = c;
  info.input = frames.spec();
  info.data_hash = data.set().data_hash();
  info.label_hash = data.set().label_hash();
  info.training = {
      {"dataset", data.set().path().string()},
      {"epochs", o.epochs},
      {"batch", o.batch},
      {"gan", o.gan},
      {"lambda_l1", o.lambda_l1},
      {"learning_rate", o.learning_rate},
      {"beta1", o.beta1},
      {"lr_decay", o.lr_decay ? "constant for the first half, then linear to 0" : "none"},
      {"seed", o.seed},
      {"augment", o.augment},
      {"frame_stride", o.frame_stride},
      {"augment_ranges",
       {{"contrast", o.augment_ranges.contrast},
        {"brightness", o.augment_ranges.brightness},
        {"gamma", o.augment_ranges.gamma}}},
      {"target", "real gaze map / its max"},
      {"real_map", {{"window_s", data.real_settings().window_s}, {"sigma_frac", data.real_settings().sigma_frac}}},
      {"train_frames", result.train_frames},
      {"val_frames", result.val_frames},
      {"frames_without_gaze", result.frames_without_gaze}};
  if (plan.shards > 1) info.training["shards"] = plan.shards;
  std::vector<float> best(g.parameters().values().begin(), g.parameters().values().end());
  auto save = [&] {
    if (comm.rank() == 0) save_gaze_model(o.out, info, g);
  };

  const GazeValidation initial = shards.validate(g, data);
  result.initial_val_kl = initial.kl;
  result.initial_val_cc = initial.cc;
  result.blob_val_kl = initial.blob_kl;
  result.blob_val_cc = initial.blob_cc;

  std::vector<std::mt19937_64> shuffles = shard_shuffles(plan, o.seed * 1000003ull + 17);
  const ShardSteps schedule(plan, o.batch, shards.train_sizes);
  const long steps = schedule.steps();
  const long total_steps = steps * o.epochs;
  long done_steps = 0;
  const std::size_t local = static_cast<std::size_t>(plan.local());
  std::vector<nn::FloatBuffer> x_buf(local), t_buf(local), fake_buf(local);
  std::vector<std::vector<std::uint32_t>> ids(local, std::vector<std::uint32_t>(static_cast<std::size_t>(o.batch)));
  nn::FloatBuffer dmap_buf, dgan_buf, dz_buf, scratch(per);
  std::span<float> g_grads = g.parameters().grads(), d_grads = d.parameters().grads();
  ShardExchange d_exchange(comm, plan, d_grads.size(), 1), g_exchange(comm, plan, g_grads.size(), 2);
  result.bytes_sent_per_step = (o.gan ? d_exchange.bytes_sent_per_rank() : 0) + g_exchange.bytes_sent_per_rank();
  double best_kl = INFINITY;
  const int constant_epochs = (o.epochs + 1) / 2, decay_epochs = o.epochs - constant_epochs;
  for (int epoch = 1; epoch <= o.epochs && !stopped; ++epoch) {
    const float factor = o.lr_decay ? 1.0f - static_cast<float>(std::max(0, epoch - constant_epochs)) /
                                                 static_cast<float>(decay_epochs + 1)
                                    : 1.0f;
    opt_g.options().learning_rate = o.learning_rate * factor;
    opt_d.options().learning_rate = o.learning_rate * factor;
    for (std::size_t j = 0; j < local; ++j) std::shuffle(shards.train[j].begin(), shards.train[j].end(), shuffles[j]);
    double l1_sum = 0, d_sum = 0, gan_sum = 0, last_report = 0;
    long seen = 0;
    for (long s = 0; s < steps; ++s) {
      const long n_step = schedule.samples(s);
      const nn::DropoutControl control{nn::DropoutMode::train, o.seed, static_cast<std::uint32_t>(done_steps), nullptr};
      auto control_of = [&](std::size_t j) {
        nn::DropoutControl cj = control;
        cj.sample_ids = ids[j].data();
        return cj;
      };
      // This shard's part of the batch's means (1 with one shard: the classic run's arithmetic).
      auto share = [&](int n) { return static_cast<float>(static_cast<double>(n) / static_cast<double>(n_step)); };
      int last = -1;  // the local shard whose generator forward pass the generator holds
      for (std::size_t j = 0; j < local; ++j) {
        const auto [a, b] = schedule.slice(plan.first() + static_cast<int>(j), s);
        if (a == b) continue;
        const int n = static_cast<int>(b - a);
        const nn::Shape shape = g.input_shape(n);
        nn::Tensor x = x_buf[j].tensor(shape), t = t_buf[j].tensor(shape), fake = fake_buf[j].tensor(shape),
                   dz = dz_buf.tensor(d.output_shape(n));
        for (int i = 0; i < n; ++i) {
          const std::size_t f = shards.train[j][a + static_cast<std::size_t>(i)];
          const std::uint32_t key = frames.refs()[f].key;
          ids[j][static_cast<std::size_t>(i)] = key;
          const std::uint8_t* px = frames.image(f);
          if (o.augment)
            augment_into(px, per, draw_augment(o.augment_ranges, o.seed, static_cast<std::uint64_t>(epoch), key),
                         frames.spec(), scratch.data(), x.sample(i));
          else
            nn::normalise_pixels(px, per, frames.spec(), x.sample(i));
          const std::uint8_t* target = data.target(f);
          float* ts = t.sample(i);
          for (std::size_t k = 0; k < per; ++k) ts[k] = target[k] * (1.0f / 255.0f);
        }
        nn::ConstTensor y = g.forward(x, control_of(j));
        std::memcpy(fake.data, y.data, sizeof(float) * y.size());
        last = static_cast<int>(j);
        if (o.gan) {
          // The discriminator: real pairs are 1, generated pairs 0, the objective halved (Pix2Pix).
          d.parameters().zero_grad();
          const double real_loss = nn::bce_with_logits_loss(d.forward(x, t), 1.0f, dz, 0.5f * share(n));
          d.backward(dz, {});
          const double fake_loss = nn::bce_with_logits_loss(d.forward(x, fake), 0.0f, dz, 0.5f * share(n));
          d.backward(dz, {});
          d_exchange.put(static_cast<int>(j), d_grads, {0.5 * (real_loss + fake_loss) * n});
        }
      }
      if (o.gan) {
        double d_step = 0;
        if (d_exchange.exchange(asked_to_stop(), d_grads.data(), &d_step)) {
          stopped = true;
          break;
        }
        opt_d.step(d.parameters());
        d_sum += d_step;
      }
      // The generator: lambda * L1 (+ the cGAN term through the updated discriminator). The shard
      // whose forward pass the generator still holds goes first; the others run theirs again.
      std::vector<std::size_t> order;
      if (last >= 0) order.push_back(static_cast<std::size_t>(last));
      for (std::size_t j = 0; j < local; ++j)
        if (static_cast<int>(j) != last) order.push_back(j);
      for (std::size_t j : order) {
        const auto [a, b] = schedule.slice(plan.first() + static_cast<int>(j), s);
        if (a == b) continue;
        const int n = static_cast<int>(b - a);
        const nn::Shape shape = g.input_shape(n);
        nn::Tensor x = x_buf[j].tensor(shape), t = t_buf[j].tensor(shape), fake = fake_buf[j].tensor(shape),
                   dmap = dmap_buf.tensor(shape), dgan = dgan_buf.tensor(shape), dz = dz_buf.tensor(d.output_shape(n));
        if (static_cast<int>(j) != last) g.forward(x, control_of(j));
        g.parameters().zero_grad();
        const double l1 = nn::l1_loss(fake, t.data, dmap, (o.gan ? o.lambda_l1 : 1.0f) * share(n));
        double gan = 0;
        if (o.gan) {
          gan = nn::bce_with_logits_loss(d.forward(x, fake), 1.0f, dz, share(n));
          d.backward_maps_only(dz, dgan);  // its weights are not trained here
          for (std::size_t k = 0; k < dmap.size(); ++k) dmap.data[k] += dgan.data[k];
        }
        g.backward(dmap);
        g_exchange.put(static_cast<int>(j), g_grads, {l1 * n, gan * n});
      }
      double g_step[2];
      if (g_exchange.exchange(asked_to_stop(), g_grads.data(), g_step)) {
        stopped = true;
        break;
      }
      opt_g.step(g.parameters());
      l1_sum += g_step[0];
      gan_sum += g_step[1];
      seen += n_step;
      ++done_steps;
      const double now = now_s();
      if (progress && now - last_report > 0.5) {
        last_report = now;
        GazeTrainProgress p;
        p.epoch = epoch;
        p.epochs = o.epochs;
        p.step = s + 1;
        p.steps = steps;
        p.l1 = l1_sum / static_cast<double>(seen);
        if (o.gan) {
          p.d_loss = d_sum / static_cast<double>(seen);
          p.g_gan = gan_sum / static_cast<double>(seen);
        }
        p.best_val_kl = best_kl;
        p.elapsed_s = now - t0;
        p.eta_s = p.elapsed_s / static_cast<double>(done_steps) * static_cast<double>(total_steps - done_steps);
        progress(p);
      }
    }
    if (stopped) break;
    result.epochs_run = epoch;
    const GazeValidation v = shards.validate(g, data);
    // Without validation frames the last epoch is kept.
    const bool improved = shards.val_total == 0 || v.kl < best_kl;
    if (improved) {
      best_kl = shards.val_total == 0 ? NAN : v.kl;
      result.best_epoch = epoch;
      result.best_val_kl = v.kl;
      result.best_val_cc = v.cc;
      std::copy(g.parameters().values().begin(), g.parameters().values().end(), best.begin());
      info.metrics = {{"val_kl", v.kl},           {"val_cc", v.cc},           {"val_frames", v.frames},
                      {"blob_val_kl", v.blob_kl}, {"blob_val_cc", v.blob_cc}, {"best_epoch", epoch},
                      {"epochs_run", epoch}};
      info.training["best_epoch"] = epoch;
      save();
      result.saved = true;
    }
    if (progress) {
      GazeTrainProgress p;
      p.epoch = epoch;
      p.epochs = o.epochs;
      p.step = p.steps = steps;
      p.l1 = l1_sum / static_cast<double>(std::max(1L, seen));
      if (o.gan) {
        p.d_loss = d_sum / static_cast<double>(std::max(1L, seen));
        p.g_gan = gan_sum / static_cast<double>(std::max(1L, seen));
      }
      p.val_kl = v.kl;
      p.val_cc = v.cc;
      p.best_val_kl = best_kl;
      p.elapsed_s = now_s() - t0;
      p.eta_s =
          p.elapsed_s / static_cast<double>(std::max(1L, done_steps)) * static_cast<double>(total_steps - done_steps);
      p.epoch_end = true;
      p.improved = improved;
      progress(p);
    }
  }
  result.interrupted = stopped;
  if (result.saved) {
    // The final header: the best weights, with how the run ended.
    std::copy(best.begin(), best.end(), g.parameters().values().begin());
    info.training["interrupted"] = result.interrupted;
    info.metrics["epochs_run"] = result.epochs_run;
    save();
  }
  result.seconds = now_s() - t0;
  return result;
}

}  // namespace gd
