#include "core/train/gaze_trainer.hpp"

#include <algorithm>
#include <cstring>
#include <random>
#include <thread>

#include "core/gaze/frame_gaze_stats.hpp"
#include "core/nn/adam.hpp"
#include "core/nn/gaze_loss.hpp"
#include "core/util/clock.hpp"

namespace gd {

namespace {}  // namespace

GazeTrainingData GazeTrainingData::open(const std::filesystem::path& path, const nn::GazeNetConfig& config,
                                        const GazeMapSettings& real, Problems& problems, const ProgressFn& progress,
                                        const std::atomic<bool>* cancel, int threads) {
  GazeTrainingData d;
  d.config_ = config;
  d.real_ = real;
  TrainingSetOptions so;
  so.variant = nn::DropoutVariant::uniform;  // images only: the targets are made below at the output's size
  so.spec = nn::gaze_input_spec(config);
  so.threads = threads;
  so.test_frames = false;  // the unseen tracks test; they never train or validate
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

GazeValidation validate_gaze(nn::GazeGenerator& generator, const GazeTrainingData& data,
                             const std::vector<std::size_t>& frames) {
  GazeValidation v;
  if (frames.empty()) return v;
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
  double kl = 0, cc = 0, bkl = 0, bcc = 0;
  for (std::size_t at = 0; at < frames.size(); at += batch) {
    const int n = static_cast<int>(std::min<std::size_t>(batch, frames.size() - at));
    nn::Tensor x = input.tensor(generator.input_shape(n));
    for (int i = 0; i < n; ++i)
      nn::normalise_pixels(prepared.image(frames[at + static_cast<std::size_t>(i)]), per, prepared.spec(), x.sample(i));
    nn::ConstTensor y = generator.predict(x);
    for (int i = 0; i < n; ++i) {
      const cv::Mat est(c.height, c.width, CV_32F, const_cast<float*>(y.sample(i)));
      const FrameGazeStats s = calc.compare(data.real_map(frames[at + static_cast<std::size_t>(i)]), &est);
      kl += s.vs_estimated->kl;
      cc += s.vs_estimated->cc;
      bkl += s.vs_blob->kl;
      bcc += s.vs_blob->cc;
    }
  }
  const double m = static_cast<double>(frames.size());
  v.frames = static_cast<long>(frames.size());
  v.kl = kl / m;
  v.cc = cc / m;
  v.blob_kl = bkl / m;
  v.blob_cc = bcc / m;
  return v;
}

GazeTrainResult train_gaze_network(const GazeTrainingData& data, const GazeTrainOptions& o,
                                   const GazeTrainProgressFn& progress, const std::atomic<bool>* cancel) {
  const double t0 = now_s();
  GazeTrainResult result;
  result.out = o.out;
  result.train_frames = static_cast<long>(data.train().size());
  result.val_frames = static_cast<long>(data.val().size());
  result.frames_without_gaze = data.frames_without_gaze();
  if (data.train().empty())
    throw InputError(data.set().path().string(), 0, "",
                     "expected training frames with gaze on the seen tracks, found none (" +
                         std::to_string(data.frames_without_gaze()) + " frames without gaze)");
  auto cancelled = [&] { return cancel && *cancel; };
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
      {"augment_ranges",
       {{"contrast", o.augment_ranges.contrast},
        {"brightness", o.augment_ranges.brightness},
        {"gamma", o.augment_ranges.gamma}}},
      {"target", "real gaze map / its max"},
      {"real_map", {{"window_s", data.real_settings().window_s}, {"sigma_frac", data.real_settings().sigma_frac}}},
      {"train_frames", result.train_frames},
      {"val_frames", result.val_frames},
      {"frames_without_gaze", result.frames_without_gaze}};
  std::vector<float> best(g.parameters().values().begin(), g.parameters().values().end());

  const GazeValidation initial = validate_gaze(g, data, data.val());
  result.initial_val_kl = initial.kl;
  result.initial_val_cc = initial.cc;
  result.blob_val_kl = initial.blob_kl;
  result.blob_val_cc = initial.blob_cc;

  std::vector<std::size_t> order = data.train();
  std::mt19937_64 shuffle(o.seed * 1000003ull + 17);
  const long steps = (static_cast<long>(order.size()) + o.batch - 1) / o.batch;
  const long total_steps = steps * o.epochs;
  long done_steps = 0;
  nn::FloatBuffer x_buf, t_buf, fake_buf, dmap_buf, dgan_buf, dz_buf, scratch(per);
  std::vector<std::uint32_t> ids(static_cast<std::size_t>(o.batch));
  double best_kl = INFINITY;
  const int constant_epochs = (o.epochs + 1) / 2, decay_epochs = o.epochs - constant_epochs;
  for (int epoch = 1; epoch <= o.epochs && !cancelled(); ++epoch) {
    const float factor = o.lr_decay ? 1.0f - static_cast<float>(std::max(0, epoch - constant_epochs)) /
                                                 static_cast<float>(decay_epochs + 1)
                                    : 1.0f;
    opt_g.options().learning_rate = o.learning_rate * factor;
    opt_d.options().learning_rate = o.learning_rate * factor;
    std::shuffle(order.begin(), order.end(), shuffle);
    double l1_sum = 0, d_sum = 0, gan_sum = 0, last_report = 0;
    long seen = 0;
    for (long s = 0; s < steps && !cancelled(); ++s) {
      const std::size_t a = static_cast<std::size_t>(s) * o.batch;
      const int n = static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(o.batch), order.size() - a));
      const nn::Shape shape = g.input_shape(n), dshape = d.output_shape(n);
      nn::Tensor x = x_buf.tensor(shape), t = t_buf.tensor(shape), fake = fake_buf.tensor(shape),
                 dmap = dmap_buf.tensor(shape), dgan = dgan_buf.tensor(shape), dz = dz_buf.tensor(dshape);
      for (int i = 0; i < n; ++i) {
        const std::size_t f = order[a + static_cast<std::size_t>(i)];
        ids[static_cast<std::size_t>(i)] = static_cast<std::uint32_t>(f);
        const std::uint8_t* px = frames.image(f);
        if (o.augment)
          augment_into(px, per, draw_augment(o.augment_ranges, o.seed, static_cast<std::uint64_t>(epoch), f),
                       frames.spec(), scratch.data(), x.sample(i));
        else
          nn::normalise_pixels(px, per, frames.spec(), x.sample(i));
        const std::uint8_t* target = data.target(f);
        float* ts = t.sample(i);
        for (std::size_t k = 0; k < per; ++k) ts[k] = target[k] * (1.0f / 255.0f);
      }
      const nn::DropoutControl control{nn::DropoutMode::train, o.seed, static_cast<std::uint32_t>(done_steps),
                                       ids.data()};
      nn::ConstTensor y = g.forward(x, control);
      std::memcpy(fake.data, y.data, sizeof(float) * y.size());
      if (o.gan) {
        // The discriminator: real pairs are 1, generated pairs 0, the objective halved (Pix2Pix).
        d.parameters().zero_grad();
        const double real_loss = nn::bce_with_logits_loss(d.forward(x, t), 1.0f, dz, 0.5f);
        d.backward(dz, {});
        const double fake_loss = nn::bce_with_logits_loss(d.forward(x, fake), 0.0f, dz, 0.5f);
        d.backward(dz, {});
        opt_d.step(d.parameters());
        d_sum += 0.5 * (real_loss + fake_loss) * n;
      }
      // The generator: lambda * L1 (+ the cGAN term through the updated discriminator).
      g.parameters().zero_grad();
      const double l1 = nn::l1_loss(fake, t.data, dmap, o.gan ? o.lambda_l1 : 1.0f);
      if (o.gan) {
        gan_sum += nn::bce_with_logits_loss(d.forward(x, fake), 1.0f, dz) * n;
        d.backward(dz, dgan);
        for (std::size_t k = 0; k < dmap.size(); ++k) dmap.data[k] += dgan.data[k];
      }
      g.backward(dmap);
      opt_g.step(g.parameters());
      l1_sum += l1 * n;
      seen += n;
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
    if (cancelled()) break;
    result.epochs_run = epoch;
    const GazeValidation v = validate_gaze(g, data, data.val());
    // Without validation frames the last epoch is kept.
    const bool improved = data.val().empty() || v.kl < best_kl;
    if (improved) {
      best_kl = data.val().empty() ? NAN : v.kl;
      result.best_epoch = epoch;
      result.best_val_kl = v.kl;
      result.best_val_cc = v.cc;
      std::copy(g.parameters().values().begin(), g.parameters().values().end(), best.begin());
      info.metrics = {{"val_kl", v.kl},           {"val_cc", v.cc},           {"val_frames", v.frames},
                      {"blob_val_kl", v.blob_kl}, {"blob_val_cc", v.blob_cc}, {"best_epoch", epoch},
                      {"epochs_run", epoch}};
      info.training["best_epoch"] = epoch;
      save_gaze_model(o.out, info, g);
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
  result.interrupted = cancelled();
  if (result.saved) {
    // The final header: the best weights, with how the run ended.
    std::copy(best.begin(), best.end(), g.parameters().values().begin());
    info.training["interrupted"] = result.interrupted;
    info.metrics["epochs_run"] = result.epochs_run;
    save_gaze_model(o.out, info, g);
  }
  result.seconds = now_s() - t0;
  return result;
}

}  // namespace gd
