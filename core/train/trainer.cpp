#include "core/train/trainer.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include "core/input/batch_builder.hpp"
#include "core/nn/adam.hpp"
#include "core/nn/check.hpp"
#include "core/nn/loss.hpp"
#include "core/util/clock.hpp"
#include "core/util/format.hpp"
#include "core/util/problem.hpp"

namespace gd {

namespace {

// Every shard's frame counts, one row per shard: train follow, train overtake, val follow, val overtake.
constexpr int kCountColumns = 4;
int count_column(SampleSplit split, NetworkKind kind) {
  return (split == SampleSplit::val ? 2 : 0) + (kind == NetworkKind::overtake ? 1 : 0);
}

struct Run {
  const TrainingSet& data;
  const TrainOptions& o;
  const TrainProgressFn& progress;
  const std::atomic<bool>* cancel;
  nn::ThreadPool& pool;
  Collective& comm;
  const ShardPlan& plan;
  std::vector<long> shard_counts;  // shards x kCountColumns
  double start = now_s();
  long total_steps = 0, done_steps = 0;
  // Validation (and saving) after each epoch costs time that the steps do not show: the ETA adds
  // the mean of what the epoch ends have cost so far; before the first one, a forward pass per
  // validation frame at a third of a training sample's time (forward + backward ~ 3 forwards).
  int total_epoch_ends = 0, done_epoch_ends = 0, batch = 64;
  long val_frames = 0;    // of the network in training
  int networks_left = 0;  // not started yet: each will validate its initial weights too
  double val_s = 0;
  double step_s = 0;     // time spent in training steps
  bool stopped = false;  // a stop every rank has agreed on at a step's exchange
  std::size_t bytes_sent_per_step = 0;
  bool cancelled() const { return stopped; }
  bool asked_to_stop() const { return cancel && *cancel; }  // here, not yet agreed
  std::vector<long> sizes(SampleSplit split, NetworkKind kind) const {
    std::vector<long> out;
    for (int s = 0; s < plan.shards; ++s)
      out.push_back(shard_counts[static_cast<std::size_t>(s * kCountColumns + count_column(split, kind))]);
    return out;
  }
  long total(SampleSplit split, NetworkKind kind) const {
    long n = 0;
    for (long v : sizes(split, kind)) n += v;
    return n;
  }
  double eta() const {
    const double per_step = step_s / static_cast<double>(std::max(1L, done_steps));
    const double per_val =
        done_epoch_ends > 0 ? val_s / done_epoch_ends : per_step / batch * static_cast<double>(val_frames) / 3;
    return per_step * static_cast<double>(total_steps - done_steps) +
           per_val * (total_epoch_ends - done_epoch_ends + networks_left);
  }
};

long steps_per_epoch(const Run& run, NetworkKind kind) {
  return ShardSteps(run.plan, run.o.batch, run.sizes(SampleSplit::train, kind)).steps();
}

std::vector<long> local_counts(const PreparedFrames& frames, const ShardPlan& plan) {
  std::vector<long> counts(static_cast<std::size_t>(plan.local() * kCountColumns), 0);
  for (const FrameRef& r : frames.refs())
    if (r.split != SampleSplit::test)
      ++counts[static_cast<std::size_t>((plan.shard_of(r.key) - plan.first()) * kCountColumns +
                                        count_column(r.split, r.network))];
  return counts;
}

// Validation runs in batches of this many frames, built by a builder of that size.
constexpr int kValidationBatch = 128;

// The sum of the absolute errors (deterministic mode) over `indices`, in batches in the order given.
double validation_error_sum(nn::PilotNet& net, BatchBuilder& b, std::span<const std::size_t> indices) {
  double sum = 0;
  for (std::size_t at = 0; at < indices.size(); at += kValidationBatch) {
    auto chunk = indices.subspan(at, std::min<std::size_t>(kValidationBatch, indices.size() - at));
    nn::ConstTensor y = net.predict(b.build(chunk));
    for (std::size_t i = 0; i < chunk.size(); ++i) sum += std::abs(y.data[i] - b.targets()[i]);
  }
  return sum;
}

// The validation MAE over every rank's share, summed per shard and the shards along the tree.
double sharded_validation_mae(Run& run, nn::PilotNet& net, BatchBuilder& b,
                              const std::vector<std::vector<std::size_t>>& val, long total) {
  if (total == 0) return NAN;
  return sum_over_shards(run.comm, run.plan, 1,
                         [&](int j, double* sum) {
                           const auto& frames = val[static_cast<std::size_t>(j)];
                           if (frames.empty()) return false;
                           *sum = validation_error_sum(net, b, frames);
                           return true;
                         })[0] /
         static_cast<double>(total);
}

}  // namespace

double validation_mae(nn::PilotNet& net, const PreparedFrames& frames, std::span<const std::size_t> indices, float dp) {
  if (indices.empty()) return NAN;
  BatchBuilder b(frames, dp, kValidationBatch);
  b.set_pool(&net.pool());
  return validation_error_sum(net, b, indices) / static_cast<double>(indices.size());
}

// Trains one network in place; `save` writes the model file with this network's best weights so far.
// Each step: every local shard's share of the global batch through forward and backward on its own,
// its gradient into the exchange, then every rank applies the same summed gradient (shards.hpp).
static NetworkResult train_network(Run& run, nn::PilotNet& net, NetworkKind kind, bool fine_tune,
                                   const std::function<void()>& save) {
  const PreparedFrames& frames = run.data.frames();
  const TrainOptions& o = run.o;
  const ShardPlan& plan = run.plan;
  NetworkResult r;
  const std::vector<std::size_t> train_all = frames.select(SampleSplit::train, kind),
                                 val_all = frames.select(SampleSplit::val, kind);
  std::vector<std::vector<std::size_t>> train = split_by_shard(frames, train_all, plan),
                                        val = split_by_shard(frames, val_all, plan);
  r.train_frames = run.total(SampleSplit::train, kind);
  r.val_frames = run.total(SampleSplit::val, kind);
  const char* name = to_string(kind);
  nn::Adam adam(net.parameters(), {o.learning_rate});
  BatchBuilder builder(frames, o.dp, o.batch), val_builder(frames, o.dp, kValidationBatch);
  builder.set_pool(&net.pool());
  val_builder.set_pool(&net.pool());  // one for every validation of this network
  net.reserve(o.batch);
  std::vector<float> best(net.parameters().values().begin(), net.parameters().values().end());
  nn::FloatBuffer dy(static_cast<std::size_t>(o.batch));
  std::span<float> grads = net.parameters().grads();
  ShardExchange exchange(run.comm, plan, grads.size(), 1);
  run.bytes_sent_per_step = exchange.bytes_sent_per_rank();
  run.val_frames = r.val_frames;
  run.batch = o.batch;
  run.networks_left = std::max(0, run.networks_left - 1);
  r.initial_val_mae = sharded_validation_mae(run, net, val_builder, val, r.val_frames);
  // Fine-tuning never makes a network worse on validation: its starting weights are a candidate.
  double best_mae = fine_tune && std::isfinite(r.initial_val_mae) ? r.initial_val_mae : INFINITY;
  std::string diverged;  // why the steps stopped early, when the loss went NaN or infinite
  std::vector<std::mt19937_64> shuffles = shard_shuffles(plan, o.seed * 1000003ull + static_cast<std::uint64_t>(kind));
  const ShardSteps schedule(plan, o.batch, run.sizes(SampleSplit::train, kind));
  const long steps = schedule.steps();
  for (int epoch = 1; epoch <= o.epochs && !run.cancelled(); ++epoch) {
    for (int j = 0; j < plan.local(); ++j)
      std::shuffle(train[static_cast<std::size_t>(j)].begin(), train[static_cast<std::size_t>(j)].end(),
                   shuffles[static_cast<std::size_t>(j)]);
    double loss_sum = 0;
    long seen = 0;
    double last_report = 0;
    double steps_start = now_s();
    for (long s = 0; s < steps; ++s) {
      const long n = schedule.samples(s);
      for (int j = 0; j < plan.local(); ++j) {
        const auto [a, b] = schedule.slice(plan.first() + j, s);
        if (a == b) continue;
        std::span<const std::size_t> idx(train[static_cast<std::size_t>(j)].data() + a, b - a);
        nn::PilotNetBatch batch =
            builder.build(idx, o.augment ? &o.augment_ranges : nullptr, o.seed, static_cast<std::uint64_t>(epoch));
        nn::DropoutControl control{nn::DropoutMode::train, o.seed ^ (static_cast<std::uint64_t>(kind) << 40),
                                   static_cast<std::uint32_t>((epoch - 1) * steps + s), builder.sample_ids()};
        nn::ConstTensor y = net.forward(batch, control);
        nn::Tensor g = dy.tensor(y.shape);
        nn::LossValue loss = nn::mse_loss(y, builder.targets(), g, n);
        net.parameters().zero_grad();
        net.backward(g);
        exchange.put(j, grads, {loss.mse * static_cast<double>(b - a)});
      }
      double step_loss = 0;
      if (exchange.exchange(run.asked_to_stop(), grads.data(), &step_loss)) {
        run.stopped = true;
        break;
      }
      // Every rank sums the same losses, so every rank stops here alike. With good weights to keep
      // (an epoch, or --init's) the network stops there and keeps them; with none it is a failure.
      if (!std::isfinite(step_loss)) {
        diverged = std::string("training diverged: the ") + name + " network's loss became " +
                   (std::isnan(step_loss) ? "NaN" : "infinite") + " at epoch " + std::to_string(epoch) + ", step " +
                   std::to_string(s + 1) + " with a learning rate of " + shortest(o.learning_rate) +
                   " (try a smaller --lr)";
        if (best_mae == INFINITY) throw InputError("", 0, "--lr", diverged + "; no model was written");
        break;
      }
      adam.step(net.parameters());
      loss_sum += step_loss;
      seen += n;
      ++run.done_steps;
      double t = now_s();
      run.step_s += t - steps_start;
      steps_start = t;
      if (run.progress && t - last_report > 0.5) {
        last_report = t;
        run.progress({.network = name,
                      .epoch = epoch,
                      .epochs = o.epochs,
                      .step = s + 1,
                      .steps = steps,
                      .loss = loss_sum / static_cast<double>(seen),
                      .best_val_mae = best_mae,
                      .elapsed_s = t - run.start,
                      .eta_s = run.eta()});
      }
    }
    if (run.cancelled() || !diverged.empty()) break;
    const double epoch_end_start = now_s();
    r.epochs_run = epoch;
    // Without validation frames the train loss decides (and says so in the note).
    double mae = r.val_frames == 0 ? std::sqrt(loss_sum / std::max(1L, seen))
                                   : sharded_validation_mae(run, net, val_builder, val, r.val_frames);
    bool improved = mae < best_mae;
    if (improved) {
      best_mae = mae;
      r.best_epoch = epoch;
      std::copy(net.parameters().values().begin(), net.parameters().values().end(), best.begin());
      save();
    }
    run.val_s += now_s() - epoch_end_start;
    ++run.done_epoch_ends;
    if (run.progress)
      run.progress({.network = name,
                    .epoch = epoch,
                    .epochs = o.epochs,
                    .step = steps,
                    .steps = steps,
                    .loss = loss_sum / static_cast<double>(std::max(1L, seen)),
                    .val_mae = mae,
                    .best_val_mae = best_mae,
                    .elapsed_s = now_s() - run.start,
                    .eta_s = run.eta(),
                    .epoch_end = true,
                    .improved = improved});
  }
  std::copy(best.begin(), best.end(), net.parameters().values().begin());
  r.best_val_mae = best_mae;
  r.trained = r.best_epoch > 0 || (fine_tune && std::isfinite(best_mae));
  if (r.val_frames == 0)
    r.note = "no validation frames: the best epoch is chosen by the train loss";
  else if (fine_tune && r.best_epoch == 0 && r.epochs_run > 0)
    r.note = "no epoch beat the starting weights on validation: they are kept";
  if (!diverged.empty())
    r.note = diverged + ": stopped, and the best weights so far (" +
             (r.best_epoch > 0 ? "epoch " + std::to_string(r.best_epoch) : std::string("the starting ones")) +
             ") are kept";
  return r;
}

TrainResult train_driving_model(const TrainingSet& data, const TrainOptions& o, const TrainProgressFn& progress,
                                const std::atomic<bool>* cancel) {
  const double t0 = now_s();
  const PreparedFrames& frames = data.frames();
  nn::ThreadPool pool(o.threads);
  Collective& comm = o.collective ? *o.collective : single_process();
  GD_CHECK(data.shards().ranks == comm.size() && data.shards().rank == comm.rank(),
           "the training data was prepared for another set of processes");
  Run run{data,          o,
          progress,      cancel,
          pool,          comm,
          data.shards(), gather_counts(comm, data.shards(), local_counts(frames, data.shards()), kCountColumns)};
  const long follow_frames = run.total(SampleSplit::train, NetworkKind::follow);
  const long overtake_frames = run.total(SampleSplit::train, NetworkKind::overtake);
  if (follow_frames == 0)
    throw InputError(data.path().string(), 0, "",
                     "no training frames for the follow network (frames outside overtake segments on seen tracks)");

  // Start from scratch or from --init.
  std::optional<nn::DrivingModel> init;
  if (o.init) {
    Problems warnings;
    init.emplace(nn::load_driving_model(*o.init, pool, &warnings));
    if (!(init->info.input == frames.spec()))
      throw InputError(o.init->string(), 0, "input",
                       "expected the input spec the training data was prepared with, found another one");
  }
  nn::DrivingModelInfo info;
  info.variant = o.variant;
  info.dp = o.dp;
  info.input = frames.spec();
  info.data_hash = data.data_hash();
  info.label_hash = data.label_hash();
  info.training = {{"epochs", o.epochs},
                   {"batch", o.batch},
                   {"learning_rate", o.learning_rate},
                   {"seed", o.seed},
                   {"augment", o.augment},
                   {"init", o.init ? o.init->string() : ""},
                   {"dataset", data.path().string()},
                   {"min_overtake_frames", o.min_overtake_frames},
                   {"overtake_start", o.overtake_from_follow ? "follow" : "scratch"}};
  // Part of the recipe, as the batch is: the model depends on the shards, not on the processes.
  if (data.shards().shards > 1) info.training["shards"] = data.shards().shards;
  if (!o.gaze_model.empty()) info.training["gaze_model"] = o.gaze_model;
  // Provenance: which drives, by content, and how their gaze was paired with their frames.
  nlohmann::json drives = nlohmann::json::array();
  for (const TrainingDrive& d : data.training_drives())
    drives.push_back({{"name", d.name}, {"hash", d.hash}, {"gaze_pairing", d.pairing}});
  info.training["drives"] = drives;
  auto follow = init ? std::move(init->follow) : std::make_unique<nn::PilotNet>(pool, o.seed);
  std::unique_ptr<nn::PilotNet> overtake;
  const bool train_overtake = overtake_frames >= o.min_overtake_frames;
  if (train_overtake)
    overtake = init && init->overtake ? std::move(init->overtake) : std::make_unique<nn::PilotNet>(pool, o.seed + 1);
  else if (init && init->overtake)
    overtake = std::move(init->overtake);  // keep the old one; too few frames to retrain it
  follow->set_pool(pool);
  if (overtake) overtake->set_pool(pool);
  info.follow = {nn::NetworkStatus::initialised, 0, ""};
  info.overtake =
      overtake
          ? nn::NetworkInfo{init && init->overtake ? init->info.overtake.status : nn::NetworkStatus::initialised, 0, ""}
          : nn::NetworkInfo{nn::NetworkStatus::not_trained, overtake_frames,
                            std::to_string(overtake_frames) + " overtake frames < " +
                                std::to_string(o.min_overtake_frames) + ": the follow network serves overtake frames"};
  run.total_steps = o.epochs * (steps_per_epoch(run, NetworkKind::follow) +
                                (train_overtake ? steps_per_epoch(run, NetworkKind::overtake) : 0));
  run.total_epoch_ends = o.epochs * (train_overtake ? 2 : 1);
  run.networks_left = train_overtake ? 2 : 1;

  // The checkpoint holds the best of each network so far (an untrained overtake network is left out).
  auto save = [&] {
    if (comm.rank() != 0) return;  // the others hold the same weights
    nn::DrivingModelInfo i = info;
    bool overtake_ok = overtake && i.overtake.status != nn::NetworkStatus::initialised;
    if (!overtake_ok && i.overtake.status != nn::NetworkStatus::not_trained)
      i.overtake = {nn::NetworkStatus::not_trained, overtake_frames, "not trained yet (checkpoint during training)"};
    nn::save_driving_model(o.out, i, *follow, overtake_ok ? overtake.get() : nullptr);
  };
  TrainResult result;
  result.out = o.out;
  const bool fine_tune_follow = init.has_value();
  const bool fine_tune_overtake = init && init->info.overtake.status == nn::NetworkStatus::trained;
  result.follow = train_network(run, *follow, NetworkKind::follow, fine_tune_follow, [&] {
    info.follow = {nn::NetworkStatus::trained, follow_frames, ""};
    save();
  });
  if (result.follow.trained) info.follow = {nn::NetworkStatus::trained, follow_frames, result.follow.note};
  if (train_overtake && !run.cancelled()) {
    if (!fine_tune_overtake && o.overtake_from_follow) {
      const auto from = follow->parameters().values();
      std::copy(from.begin(), from.end(), overtake->parameters().values().begin());
    }
    result.overtake = train_network(run, *overtake, NetworkKind::overtake, fine_tune_overtake, [&] {
      info.overtake = {nn::NetworkStatus::trained, overtake_frames, ""};
      save();
    });
    if (result.overtake.trained) info.overtake = {nn::NetworkStatus::trained, overtake_frames, result.overtake.note};
  } else if (!train_overtake) {
    result.overtake.note = info.overtake.note;
    result.overtake.train_frames = overtake_frames;
  }
  result.interrupted = run.cancelled();
  result.bytes_sent_per_step = run.bytes_sent_per_step;
  info.metrics = {{"follow",
                   {{"val_mae_deg", result.follow.best_val_mae},
                    {"best_epoch", result.follow.best_epoch},
                    {"train_frames", result.follow.train_frames},
                    {"val_frames", result.follow.val_frames}}},
                  {"overtake",
                   {{"val_mae_deg", result.overtake.best_val_mae},
                    {"best_epoch", result.overtake.best_epoch},
                    {"train_frames", result.overtake.train_frames},
                    {"val_frames", result.overtake.val_frames}}}};
  info.training["interrupted"] = result.interrupted;
  if (result.follow.trained) save();  // the final header (metrics), with the best weights restored
  result.seconds = now_s() - t0;
  return result;
}

}  // namespace gd
