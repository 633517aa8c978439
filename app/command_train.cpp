// `gazedrop train DATASET --out MODEL ...`: trains the follow and overtake networks of a driving
// model set on a dataset's seen tracks, keeping the best epoch by validation MAE.
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <iostream>

#include "app/command_table.hpp"
#include "app/interrupt.hpp"
#include "app/processes.hpp"
#include "core/gaze/estimated_gaze.hpp"
#include "core/input/gaze_provider.hpp"
#include "core/train/trainer.hpp"
#include "core/util/format.hpp"

namespace gd::app {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// A validation MAE above this share of the zero baseline's is "near" it.
constexpr double kNearZeroBaseline = 0.9;

struct TrainArgs {
  std::string dataset, out, variant, init, gaze_model;
  double dp = NAN, lr = NAN;
  int epochs = 10, batch = 64, threads = 2, progress_fd = -1, shards = 0;
  long min_overtake = 200;
  std::string overtake_start = "follow";
  std::uint64_t seed = 1;
  bool no_augment = false, force = false, json = false;
};

json network_json(const NetworkResult& r) {
  return {{"trained", r.trained},
          {"train_frames", r.train_frames},
          {"val_frames", r.val_frames},
          {"epochs_run", r.epochs_run},
          {"best_epoch", r.best_epoch},
          {"val_mae_deg", std::isfinite(r.best_val_mae) ? json(r.best_val_mae) : json(nullptr)},
          {"initial_val_mae_deg", std::isfinite(r.initial_val_mae) ? json(r.initial_val_mae) : json(nullptr)},
          {"note", r.note}};
}

// A network whose validation MAE ends close to always steering 0 has most likely learnt a constant
// (the plateau a high drop rate can hold it on): say so, since its file looks like any other.
// The mean |steering| of each network's validation frames over every rank's share (NaN for none):
// the error of always steering 0.
std::array<double, 2> zero_baselines(Collective& procs, const TrainingSet& data) {
  std::vector<double> sums(4, 0.0);  // |steering| follow, overtake; counts follow, overtake
  for (const FrameRef& f : data.frames().refs())
    if (f.split == SampleSplit::val) {
      const std::size_t k = f.network == NetworkKind::overtake ? 1 : 0;
      sums[k] += std::fabs(f.steering);
      sums[2 + k] += 1;
    }
  sums = sum_doubles_over_ranks(procs, sums);
  return {sums[2] > 0 ? sums[0] / sums[2] : NAN, sums[3] > 0 ? sums[1] / sums[3] : NAN};
}

// A network whose validation MAE ends close to always steering 0 has most likely learnt a constant
// (the plateau a high drop rate can hold it on): say so, since its file looks like any other.
void warn_if_near_zero_baseline(const std::array<double, 2>& zero, const TrainResult& r) {
  auto check = [&](const char* name, const NetworkResult& n, double zero) {
    if (!n.trained || !std::isfinite(n.best_val_mae) || !std::isfinite(zero)) return;
    if (n.best_val_mae < kNearZeroBaseline * zero) return;
    std::cerr
        << "gazedrop train: warning: the " << name << " network's validation MAE " << fixed(n.best_val_mae, 4)
        << " deg is within " << static_cast<int>(std::lround(100 * (1 - kNearZeroBaseline)))
        << "% of always steering 0 (" << fixed(zero, 4)
        << " deg): it has probably learnt a near-constant output; try another --seed, a lower --dp or more epochs\n";
  };
  check("follow", r.follow, zero[0]);
  check("overtake", r.overtake, zero[1]);
}

int run_train(const TrainArgs& a, Collective& procs) {
  const bool speak = procs.rank() == 0;  // rank 0 speaks for the run
  if (!speak) Progress::set_quiet(true);
  auto variant = nn::parse_dropout_variant(a.variant.empty() ? "real" : a.variant);
  if (!variant)
    throw InputError("", 0, "--variant", "expected uniform, real, estimated or blob, found '" + a.variant + "'");
  TrainOptions o;
  o.variant = *variant;
  o.dp = std::isnan(a.dp) ? nn::default_dp(o.variant) : static_cast<float>(a.dp);
  if (!a.init.empty()) {
    o.init = a.init;
    // Fine-tuning keeps the model's variant and dp unless they are given.
    Problems w;
    nn::ThreadPool pool(1);
    nn::DrivingModel m = nn::load_driving_model(a.init, pool, &w);
    if (a.variant.empty()) o.variant = m.info.variant;
    if (std::isnan(a.dp)) o.dp = m.info.dp;
  }
  if (!(o.dp >= 0 && o.dp <= 1))
    throw InputError("", 0, "--dp", "expected a drop probability in [0,1], found " + shortest(o.dp));
  o.epochs = a.epochs;
  o.batch = a.batch;
  // Fine-tuning takes smaller steps, so that a few epochs on edited labels refine rather than relearn.
  o.learning_rate = static_cast<float>(std::isnan(a.lr) ? (a.init.empty() ? 1e-3 : 1e-4) : a.lr);
  if (!std::isfinite(o.learning_rate))
    throw InputError("", 0, "--lr",
                     "expected a learning rate a float can hold (below 3.4e38), found " + shortest(a.lr));
  o.seed = a.seed;
  o.min_overtake_frames = a.min_overtake;
  o.overtake_from_follow = a.overtake_start == "follow";
  o.augment = !a.no_augment;
  o.threads = a.threads;
  o.out = a.out;
  o.collective = &procs;
  const ShardPlan plan = shard_plan(procs, a.shards, o.batch);
  std::error_code ec;
  if (speak && fs::exists(o.out, ec) && !a.force)
    throw InputError(o.out.string(), 0, "", "exists already (use --force to replace it)");
  // The estimated variant: the gaze model's maps cached by `gazedrop gaze estimate`, else the model run on
  // the frames (estimated_maps_for).
  EstimatedMapFn estimated;
  if (!a.gaze_model.empty()) require_usable_gaze_model(a.gaze_model, "--gaze-model");  // named: must load, used or not
  if (o.variant == nn::DropoutVariant::estimated) {
    EstimatedMaps maps = estimated_maps_for(
        a.dataset, a.gaze_model.empty() ? std::nullopt : std::optional<fs::path>(a.gaze_model), true);
    if (!maps.note.empty() && speak) std::cerr << "gazedrop: " << maps.note << "\n";
    o.gaze_model = maps.identity;
    estimated = std::move(maps.fn);
    if (speak) std::cerr << "gazedrop train: estimated gaze maps of gaze model " << o.gaze_model << "\n";
  }
  if (speak && !o.out.parent_path().empty()) fs::create_directories(o.out.parent_path(), ec);

  InterruptGuard interrupt;
  FILE* progress_pipe = speak && a.progress_fd >= 0 ? ::fdopen(::dup(a.progress_fd), "w") : nullptr;
  auto emit = [&](const json& j) {
    if (!progress_pipe) return;
    std::fputs((j.dump() + "\n").c_str(), progress_pipe);
    std::fflush(progress_pipe);
  };
  Problems problems;
  TrainingSetOptions so;
  so.variant = o.variant;
  so.threads = o.threads;
  so.test_frames = false;
  so.estimated = estimated;
  so.shards = plan;
  if (o.init) {
    nn::ThreadPool pool(1);
    so.spec = nn::load_driving_model(*o.init, pool).info.input;
  }
  if (speak) {
    std::cerr << "gazedrop train: preparing the frames of " << a.dataset << " (" << to_string(o.variant)
              << " gaze maps)\n";
    say_processes(procs, plan);
  }
  emit({{"event", "prepare"}});
  Progress prep("preparing", 1);
  TrainingSet data = TrainingSet::open(
      a.dataset, so, problems,
      [&](long done, long total) {
        prep.set_total(total);
        prep.update(done);
      },
      &InterruptGuard::flag());
  prep.finish();
  print_problems_of_ranks(procs, problems);
  if (any_rank(procs, data.cancelled())) {
    if (speak) std::cerr << "gazedrop train: interrupted while preparing; nothing was written\n";
    return exit_failed;
  }
  require_rank0_value(procs, "data and label hash", data.data_hash() + "/" + data.label_hash());
  // Every rank's frames (each prepared its shards' only).
  const FrameSetCounts& local = data.counts();
  const std::vector<long> n =
      sum_over_ranks(procs, {local.frames[0][0], local.frames[0][1], local.frames[1][0], local.frames[1][1],
                             local.recovery, data.frames().fallback_count()});
  FrameSetCounts c = local;
  c.frames[0][0] = n[0];
  c.frames[0][1] = n[1];
  c.frames[1][0] = n[2];
  c.frames[1][1] = n[3];
  c.recovery = n[4];
  if (speak)
    std::cerr << "  frames: train " << c.frames[0][0] << " follow + " << c.frames[0][1] << " overtake, validation "
              << c.frames[1][0] << " + " << c.frames[1][1] << "; " << c.excluded << " excluded, " << c.recovery
              << " recovery; " << n[5] << " without gaze (centre blob used)\n";
  // Gaze laid over these frames from another recording is not the driver's: say so where it trains.
  std::vector<std::string> synthetic;
  for (const TrainingDrive& d : data.training_drives())
    if (d.pairing == "synthetic") synthetic.push_back(d.name);
  if (speak && !synthetic.empty()) {
    std::string names;
    for (const auto& n : synthetic) names += (names.empty() ? "" : ", ") + n;
    std::cerr << "  gaze: " << synthetic.size() << " of " << data.training_drives().size()
              << " training drives have synthetic pairing (gaze from another recording): " << names << "\n";
  }
  if (speak)
    std::cerr << "  " << to_string(o.variant) << " dropout, dp " << shortest(o.dp) << ", " << o.epochs
              << " epochs, batch " << o.batch << ", lr " << shortest(o.learning_rate) << ", seed " << o.seed
              << (o.init ? ", from " + o.init->string() : "") << "\n";
  emit({{"event", "frames"},
        {"train_follow", c.frames[0][0]},
        {"train_overtake", c.frames[0][1]},
        {"val_follow", c.frames[1][0]},
        {"val_overtake", c.frames[1][1]}});

  const bool tty = ::isatty(2);
  double epoch_started = 0;  // elapsed_s at the end of the last epoch
  TrainProgressFn show = [&](const TrainProgress& p) {
    json j = {{"event", p.epoch_end ? "epoch" : "step"},
              {"network", p.network},
              {"epoch", p.epoch},
              {"epochs", p.epochs},
              {"step", p.step},
              {"steps", p.steps},
              {"loss", p.loss},
              {"elapsed_s", p.elapsed_s}};
    if (std::isfinite(p.val_mae)) j["val_mae"] = p.val_mae;
    if (std::isfinite(p.eta_s)) j["eta_s"] = p.eta_s;
    emit(j);
    if (p.epoch_end) {
      // Samples/s over the whole epoch: training steps, validation and saving included.
      const long samples = c.frames[0][p.network == "overtake" ? 1 : 0];
      const double rate = samples / std::max(1e-9, p.elapsed_s - epoch_started);
      epoch_started = p.elapsed_s;
      std::fprintf(stderr, "%s%-8s epoch %2d/%d  loss %.5f  val MAE %.4f deg%s  %.0f samples/s  %s elapsed, ETA %s\n",
                   tty ? "\r\033[K" : "", p.network.c_str(), p.epoch, p.epochs, p.loss, p.val_mae,
                   p.improved ? " (best, saved)" : "", rate, format_duration(p.elapsed_s).c_str(),
                   format_duration(p.eta_s).c_str());
    } else if (tty) {
      std::fprintf(stderr, "\r\033[K%-8s epoch %2d/%d  step %ld/%ld  loss %.5f  ETA %s", p.network.c_str(), p.epoch,
                   p.epochs, p.step, p.steps, p.loss, format_duration(p.eta_s).c_str());
    }
  };
  TrainResult r = train_driving_model(data, o, speak ? show : TrainProgressFn(), &InterruptGuard::flag());
  const std::array<double, 2> zero = zero_baselines(procs, data);
  if (!speak) return r.interrupted ? exit_failed : exit_ok;
  warn_if_near_zero_baseline(zero, r);
  json out = {{"model", r.out.string()},
              {"variant", to_string(o.variant)},
              {"dp", o.dp},
              {"interrupted", r.interrupted},
              {"seconds", r.seconds},
              {"follow", network_json(r.follow)},
              {"overtake", network_json(r.overtake)},
              {"synthetic_gaze_drives", synthetic}};
  if (json p = processes_json(procs, plan, r.bytes_sent_per_step); !p.is_null()) out["processes"] = p;
  emit({{"event", "done"}, {"result", out}});
  if (progress_pipe) std::fclose(progress_pipe);
  if (a.json) {
    std::cout << out.dump(2) << "\n";
  } else if (a.progress_fd != 1) {  // progress on stdout (through mpirun) carries the result
    auto line = [](const char* name, const NetworkResult& n) {
      std::cout << "  " << name << ": ";
      if (!n.trained) {
        std::cout << "not trained" << (n.note.empty() ? "" : " (" + n.note + ")") << "\n";
        return;
      }
      std::cout << n.train_frames << " train / " << n.val_frames << " validation frames, best epoch " << n.best_epoch
                << " of " << n.epochs_run << ", validation MAE " << fixed(n.best_val_mae, 4) << " deg"
                << (std::isfinite(n.initial_val_mae) ? " (before: " + fixed(n.initial_val_mae, 4) + ")" : "")
                << (n.note.empty() ? "" : "; " + n.note) << "\n";
    };
    std::cout << (r.follow.trained ? "wrote " : "did not write ") << r.out.string() << " in "
              << format_duration(r.seconds) << "\n";
    line("follow", r.follow);
    line("overtake", r.overtake);
  }
  if (r.interrupted) {
    std::cerr << "gazedrop train: interrupted; "
              << (r.follow.trained ? r.out.string() + " holds the best epoch so far" : "nothing was written") << "\n";
    return exit_failed;
  }
  return exit_ok;
}

}  // namespace

void add_train_command(CLI::App& app, CommandTable& table) {
  auto a = std::make_shared<TrainArgs>();
  CLI::App* sub =
      app.add_subcommand("train", "Train a driving model set (follow + overtake PilotNets) on a dataset's seen tracks");
  sub->add_option("DATASET", a->dataset, "A dataset folder (or one drive)")->required();
  sub->add_option("--out", a->out, "The model file to write (.gdm)")->required();
  sub->add_option("--variant", a->variant,
                  "Dropout map: uniform, real (the recorded gaze; default), estimated (the "
                  "gaze network's maps: cached by `gazedrop gaze estimate`, else computed), blob");
  sub->add_option("--gaze-model", a->gaze_model,
                  "With --variant estimated: the gaze model whose maps to use, cached or computed (default: the "
                  "dataset's gaze_model, else the newest cache)");
  sub->add_option("--dp", a->dp,
                  "Drop probability range: keep probability in [1-dp, 1]; default 0.7 for real, estimated "
                  "and blob, 0.1 for uniform (the paper's); with --init, the model's")
      ->check(kFinite);
  sub->add_option("--epochs", a->epochs, "Epochs per network (default 10)")->check(CLI::PositiveNumber);
  sub->add_option("--batch", a->batch, "Batch size (default 64)")->check(CLI::Range(1, 4096));
  sub->add_option("--lr", a->lr, "Adam learning rate (default 0.001; 0.0001 with --init)")
      ->check(kFinite & CLI::PositiveNumber);
  sub->add_option("--seed", a->seed, "Seed of initialisation, shuffling, augmentation and masks (default 1)")
      ->check(kNotNegative);
  sub->add_option("--init", a->init,
                  "Fine-tune this model instead of starting from scratch (keeps its variant and dp; "
                  "an epoch is kept only when it beats the starting weights on validation)");
  sub->add_option("--threads", a->threads, "Threads (default 2)")->check(CLI::Range(1, 64));
  sub->add_option("--min-overtake-frames", a->min_overtake,
                  "Train the overtake network only with this many frames (default 200)");
  sub->add_option("--overtake-start", a->overtake_start,
                  "A new overtake network starts from the trained follow network (follow, the default) or from "
                  "random weights (scratch)")
      ->check(CLI::IsMember({"follow", "scratch"}));
  sub->add_flag("--no-augment", a->no_augment, "No contrast/brightness/gamma augmentation");
  sub->add_flag("--force", a->force, "Replace MODEL when it exists");
  sub->add_flag("--json", a->json, "Print the result as JSON");
  sub->add_option("--progress-fd", a->progress_fd, "Also write progress as JSON lines to this file descriptor")
      ->group("");
  sub->footer("Progress and logs go to stderr; Ctrl-C stops after the current step and keeps the best epoch so far.");
  sub->add_option("--shards", a->shards, shards_help)->check(CLI::Range(1, 4096));
  table.add(sub, [a] { return run_on_processes("train", [&](Collective& c) { return run_train(*a, c); }); });
}

}  // namespace gd::app
