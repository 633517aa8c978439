// `gazedrop gaze train DATASET --out GAZEMODEL [--epochs N] [--gan on|off] ...`: trains the gaze network
// (Pix2Pix U-Net, core/train/gaze_trainer.hpp) on the dataset's seen tracks, keeping the epoch with the
// best validation KL (the file is rewritten as it improves, so Ctrl-C leaves the best so far).
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "app/command_gaze.hpp"
#include "app/interrupt.hpp"
#include "app/processes.hpp"
#include "core/train/gaze_trainer.hpp"
#include "core/util/csv.hpp"
#include "core/util/format.hpp"

namespace gd::app {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct GazeTrainArgs {
  std::string dataset, out, gan = "on", size = "128x64", widths = "16,32,64,64,64";
  int epochs = 20, batch = 16, threads = 2, shards = 0, frame_stride = 1;
  double lr = 2e-4;
  std::uint64_t seed = 1;
  std::string augment;  // C,B,G ranges; empty = the trainer's defaults
  bool no_augment = false, force = false, json = false;
};

json number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

std::array<int, 5> parse_widths(const std::string& text) {
  std::array<int, 5> w{};
  std::stringstream ss(text);
  std::string part;
  int i = 0;
  while (std::getline(ss, part, ',')) {
    auto v = parse_int(part);
    if (i >= 5 || !v || *v < 1 || *v > 512)
      throw InputError("", 0, "--widths",
                       "expected 5 channel counts in 1..512 separated by commas, found '" + text + "'");
    w[static_cast<std::size_t>(i++)] = static_cast<int>(*v);
  }
  if (i != 5)
    throw InputError("", 0, "--widths", "expected 5 channel counts separated by commas, found '" + text + "'");
  return w;
}

int run_gaze_train(const GazeTrainArgs& a, Collective& procs) {
  const bool speak = procs.rank() == 0;  // rank 0 speaks for the run
  if (!speak) Progress::set_quiet(true);
  GazeTrainOptions o;
  if (a.gan != "on" && a.gan != "off") throw InputError("", 0, "--gan", "expected on or off, found '" + a.gan + "'");
  o.gan = a.gan == "on";
  const auto size = parse_map_size(a.size);
  if (!size) throw InputError("", 0, "--size", "expected WxH, found '" + a.size + "'");
  o.config.width = size->width;
  o.config.height = size->height;
  o.config.widths = parse_widths(a.widths);
  if (std::string p = nn::check_gaze_net_config(o.config); !p.empty())
    throw InputError("", 0, "--size", p.substr(p.find(':') + 2) + " (" + p.substr(0, p.find(':')) + ")");
  o.epochs = a.epochs;
  o.frame_stride = a.frame_stride;
  o.batch = a.batch;
  o.learning_rate = static_cast<float>(a.lr);
  o.seed = a.seed;
  o.augment = !a.no_augment;
  if (!a.augment.empty()) {
    std::stringstream ss(a.augment);
    std::string part;
    std::vector<double> v;
    while (std::getline(ss, part, ',')) {
      auto x = parse_double(part);
      if (!x || !std::isfinite(*x) || *x < 0 || *x > 0.95)
        throw InputError("", 0, "--augment",
                         "expected contrast,brightness,gamma ranges in 0..0.95, found '" + a.augment + "'");
      v.push_back(*x);
    }
    if (v.size() != 3)
      throw InputError("", 0, "--augment", "expected 3 ranges contrast,brightness,gamma, found '" + a.augment + "'");
    o.augment_ranges = {static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2])};
  }
  o.threads = a.threads;
  o.out = a.out;
  o.collective = &procs;
  const ShardPlan plan = shard_plan(procs, a.shards, o.batch);
  std::error_code ec;
  if (speak && fs::exists(o.out, ec) && !a.force)
    throw InputError(o.out.string(), 0, "", "exists already (use --force to replace it)");
  if (!fs::exists(a.dataset, ec))
    throw InputError(a.dataset, 0, "", "not found (expected a dataset or a drive folder)");
  if (speak && !o.out.parent_path().empty()) fs::create_directories(o.out.parent_path(), ec);

  InterruptGuard interrupt;
  Problems problems;
  if (speak) {
    std::cerr << "gazedrop gaze train: preparing the frames of " << a.dataset << " at " << o.config.width << "x"
              << o.config.height << "\n";
    say_processes(procs, plan);
  }
  Progress prep("preparing", 1);
  GazeTrainingData data = GazeTrainingData::open(
      a.dataset, o.config, {}, problems,
      [&](long done, long total) {
        prep.set_total(total);
        prep.update(done);
      },
      &InterruptGuard::flag(), o.threads, plan);
  prep.finish();
  print_problems_of_ranks(procs, problems);
  if (any_rank(procs, data.cancelled())) {
    if (speak) std::cerr << "gazedrop gaze train: interrupted while preparing; nothing was written\n";
    return exit_failed;
  }
  require_rank0_value(procs, "data and label hash", data.set().data_hash() + "/" + data.set().label_hash());
  const std::vector<long> n = sum_over_ranks(procs, {static_cast<long>(data.train().size()),
                                                     static_cast<long>(data.val().size()), data.frames_without_gaze()});
  if (speak)
    std::cerr << "  frames: train " << n[0] << ", validation " << n[1] << " (seen tracks); " << n[2]
              << " without gaze (skipped), " << data.set().counts().excluded << " excluded\n";
  if (speak)
    std::cerr << "  " << (o.gan ? "Pix2Pix (cGAN + " + shortest(o.lambda_l1) + " x L1)" : std::string("L1 only"))
              << ", " << o.epochs << " epochs, batch " << o.batch << ", Adam lr " << shortest(o.learning_rate)
              << " beta1 " << shortest(o.beta1) << ", seed " << o.seed << (o.augment ? "" : ", no augmentation")
              << "\n";

  const bool tty = ::isatty(2);
  GazeTrainProgressFn show = [&](const GazeTrainProgress& p) {
    std::string gan =
        o.gan && std::isfinite(p.d_loss) ? "  D " + fixed(p.d_loss, 3) + "  G " + fixed(p.g_gan, 3) : std::string();
    if (p.epoch_end)
      std::fprintf(stderr, "%sepoch %2d/%d  L1 %.4f%s  val KL %.4f  CC %.4f%s  %s elapsed, ETA %s\n",
                   tty ? "\r\033[K" : "", p.epoch, p.epochs, p.l1, gan.c_str(), p.val_kl, p.val_cc,
                   p.improved ? " (best, saved)" : "", format_duration(p.elapsed_s).c_str(),
                   format_duration(p.eta_s).c_str());
    else if (tty)
      std::fprintf(stderr, "\r\033[Kepoch %2d/%d  step %ld/%ld  L1 %.4f%s  ETA %s", p.epoch, p.epochs, p.step, p.steps,
                   p.l1, gan.c_str(), format_duration(p.eta_s).c_str());
  };
  GazeTrainResult r = train_gaze_network(data, o, speak ? show : GazeTrainProgressFn(), &InterruptGuard::flag());
  if (!speak) return r.interrupted ? exit_failed : exit_ok;
  json out = {{"model", r.out.string()},
              {"saved", r.saved},
              {"gan", o.gan},
              {"interrupted", r.interrupted},
              {"seconds", r.seconds},
              {"train_frames", r.train_frames},
              {"val_frames", r.val_frames},
              {"frames_without_gaze", r.frames_without_gaze},
              {"epochs_run", r.epochs_run},
              {"best_epoch", r.best_epoch},
              {"val_kl", number(r.best_val_kl)},
              {"val_cc", number(r.best_val_cc)},
              {"blob_val_kl", number(r.blob_val_kl)},
              {"blob_val_cc", number(r.blob_val_cc)},
              {"initial_val_kl", number(r.initial_val_kl)}};
  if (json p = processes_json(procs, plan, r.bytes_sent_per_step); !p.is_null()) out["processes"] = p;
  if (a.json) {
    std::cout << out.dump(2) << "\n";
  } else {
    std::cout << (r.saved ? "wrote " : "did not write ") << r.out.string() << " in " << format_duration(r.seconds)
              << "\n";
    if (r.saved)
      std::cout << "  best epoch " << r.best_epoch << " of " << r.epochs_run << ": validation KL "
                << fixed(r.best_val_kl, 4) << ", CC " << fixed(r.best_val_cc, 4) << " (centre blob: KL "
                << fixed(r.blob_val_kl, 4) << ", CC " << fixed(r.blob_val_cc, 4) << "; before training: KL "
                << fixed(r.initial_val_kl, 4) << ") on " << r.val_frames << " validation frames, " << r.train_frames
                << " train frames\n"
                << "  next: gazedrop gaze estimate " << a.dataset << " --model " << r.out.string() << "\n";
  }
  if (r.interrupted) {
    std::cerr << "gazedrop gaze train: interrupted; "
              << (r.saved ? r.out.string() + " holds the best epoch so far" : "nothing was written") << "\n";
    return exit_failed;
  }
  return exit_ok;
}

}  // namespace

void add_gaze_train_command(CLI::App& gaze, CommandTable& table) {
  auto a = std::make_shared<GazeTrainArgs>();
  CLI::App* sub = gaze.add_subcommand(
      "train", "Train the gaze network (Pix2Pix U-Net: frame -> gaze map) on a dataset's seen tracks");
  sub->add_option("DATASET", a->dataset, "A dataset folder (or one drive)")->required();
  sub->add_option("--out", a->out, "The gaze model file to write (.gdm)")->required();
  sub->add_option("--epochs", a->epochs, "Epochs (default 20)")->check(CLI::Range(1, 100000));
  sub->add_option("--frame-stride", a->frame_stride,
                  "Train and validate on every N-th frame of each drive (default 1: all; neighbouring frames of a "
                  "20 fps drive are near copies)")
      ->check(CLI::Range(1, 1000));
  sub->add_option("--gan", a->gan,
                  "on: the Pix2Pix loss cGAN + 100 x L1 with the PatchGAN discriminator (default); "
                  "off: L1 alone");
  sub->add_option("--batch", a->batch, "Batch size (default 16)")->check(CLI::Range(1, 1024));
  sub->add_option("--lr", a->lr,
                  "Adam learning rate (default 0.0002; beta1 0.5), constant for the first half of the "
                  "epochs, then decayed linearly to 0")
      ->check(CLI::PositiveNumber);
  sub->add_option("--seed", a->seed, "Seed of initialisation, shuffling, augmentation and dropout (default 1)")
      ->check(kNotNegative);
  sub->add_option("--size", a->size, "Network input and output W x H, multiples of 32 (default 128x64)");
  sub->add_option("--widths", a->widths, "Encoder channels enc1..enc5 (default 16,32,64,64,64)");
  sub->add_option("--threads", a->threads, "Threads (default 2)")->check(CLI::Range(1, 64));
  sub->add_flag("--no-augment", a->no_augment, "No contrast/brightness/gamma augmentation");
  sub->add_option("--augment", a->augment,
                  "Augmentation ranges C,B,G: contrast factor in [1-C,1+C], brightness offset in [-B,B], gamma in "
                  "[1-G,1+G] (default: docs/gaze-network.md)");
  sub->add_flag("--force", a->force, "Replace GAZEMODEL when it exists");
  sub->add_flag("--json", a->json, "Print the result as JSON");
  sub->footer(
      "The target is the real gaze map scaled to [0,1] by its maximum; frames without gaze are skipped. The epoch with "
      "the best validation KL (held-out trial, else the last 15% of each seen drive) is kept and saved as it improves. "
      "Progress goes to stderr; Ctrl-C stops after the current step and keeps the best epoch so far.\n"
      "Then: gazedrop gaze estimate DATASET --model GAZEMODEL caches the estimated maps of every drive.");
  sub->add_option("--shards", a->shards, shards_help)->check(CLI::Range(1, 1024));
  table.add(sub, [a] { return run_on_processes("gaze train", [&](Collective& c) { return run_gaze_train(*a, c); }); });
}

}  // namespace gd::app
