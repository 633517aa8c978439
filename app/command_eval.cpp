// `gazedrop eval DATASET --model MODEL [--mc T] [--test-gaze SOURCE] [--json]`: the model's MAE per
// track and for seen/unseen tracks, deterministic and with MC dropout, as the paper reports it.
// Read-only: it never writes into the dataset.
#include <cmath>
#include <iostream>
#include <map>
#include <set>

#include "app/command_table.hpp"
#include "app/interrupt.hpp"
#include "core/drive/drive_hash.hpp"
#include "core/gaze/estimated_gaze.hpp"
#include "core/infer/predictor.hpp"
#include "core/input/gaze_provider.hpp"
#include "core/train/training_set.hpp"
#include "core/util/format.hpp"

namespace gd::app {

using nlohmann::json;

namespace {

struct EvalArgs {
  std::string dataset, model, test_gaze, gaze_model;
  int mc = 0, threads = 2;
  bool json = false;
};

struct Tally {
  std::string split;
  std::set<std::string> pairings;  // of the drives' gaze: "recorded", "synthetic", "none"
  std::set<std::string> origins;   // of the drives' steering (steering_origin), "" = recorded in degrees
  long frames = 0, mc_frames = 0, no_gaze = 0;
  double abs_err = 0, mc_abs_err = 0, mc_var = 0, drop = 0, zero_abs_err = 0;
  void add(const FramePrediction& p, float target) {
    ++frames;
    abs_err += std::abs(p.deterministic - target);
    zero_abs_err += std::abs(target);
    drop += p.drop_rate;
    no_gaze += p.gaze_fallback;
    if (p.mc_passes > 0) {
      ++mc_frames;
      mc_abs_err += std::abs(p.mc_mean - target);
      mc_var += p.mc_var;
    }
  }
  void add(const Tally& t) {
    frames += t.frames;
    mc_frames += t.mc_frames;
    no_gaze += t.no_gaze;
    abs_err += t.abs_err;
    mc_abs_err += t.mc_abs_err;
    mc_var += t.mc_var;
    drop += t.drop;
    zero_abs_err += t.zero_abs_err;
    pairings.insert(t.pairings.begin(), t.pairings.end());
    origins.insert(t.origins.begin(), t.origins.end());
  }
  // "recorded", "synthetic", "none", or "mixed" when its drives differ.
  std::string pairing() const { return pairings.empty() ? "none" : pairings.size() == 1 ? *pairings.begin() : "mixed"; }
  // How the tracks' steering was converted on import; empty when every drive recorded degrees.
  std::vector<std::string> converted_origins() const {
    std::vector<std::string> v;
    for (const auto& o : origins)
      if (!o.empty()) v.push_back(o);
    return v;
  }
  static json num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }
  double mae() const { return frames ? abs_err / static_cast<double>(frames) : NAN; }
  // The trivial baseline: always steering 0 deg (the mean |steering|), so a MAE can be read against it.
  double zero_mae() const { return frames ? zero_abs_err / static_cast<double>(frames) : NAN; }
  double mc_mae() const { return mc_frames ? mc_abs_err / static_cast<double>(mc_frames) : NAN; }
  double var() const { return mc_frames ? mc_var / static_cast<double>(mc_frames) : NAN; }
  double drop_rate() const { return frames ? drop / static_cast<double>(frames) : NAN; }
  json to_json() const {
    nlohmann::ordered_json j;
    if (!split.empty()) j["split"] = split;
    j.update(nlohmann::ordered_json{{"frames", frames},
                                    {"mae_deg", num(mae())},
                                    {"mc_mae_deg", num(mc_mae())},
                                    {"mc_var_deg2", num(var())},
                                    {"drop_rate", num(drop_rate())},
                                    {"no_gaze_frames", no_gaze},
                                    {"zero_mae_deg", num(zero_mae())},
                                    {"gaze_pairing", pairing()},
                                    {"steering_unit", "deg"},
                                    {"steering_origin", converted_origins()}});
    return json(j);
  }
};

int run_eval(const EvalArgs& a) {
  PredictionSettings ps;
  ps.mc_passes = a.mc;
  ps.threads = a.threads;
  if (!a.test_gaze.empty()) {
    ps.test_gaze = nn::parse_dropout_variant(a.test_gaze);
    if (!ps.test_gaze)
      throw InputError("", 0, "--test-gaze", "expected uniform, real, estimated or blob, found '" + a.test_gaze + "'");
  }
  Problems warnings;
  if (!a.gaze_model.empty()) require_usable_gaze_model(a.gaze_model, "--gaze-model");  // named: must load, used or not
  std::unique_ptr<Predictor> predictor = load_predictor(a.model, ps, &warnings);
  std::string gaze_identity;
  EstimatedMapFn estimated;
  if (predictor->gaze_variant() == nn::DropoutVariant::estimated) {
    // The gaze model's maps (cached by `gazedrop gaze estimate`, else computed), or the newest common cache.
    EstimatedMaps maps = estimated_maps_for(
        a.dataset, a.gaze_model.empty() ? std::nullopt : std::optional<std::filesystem::path>(a.gaze_model), false);
    if (!maps.note.empty()) std::cerr << "gazedrop: " << maps.note << "\n";
    gaze_identity = maps.identity;
    estimated = std::move(maps.fn);
    Problems again;
    predictor = load_predictor(a.model, ps, &again, estimated);
    const auto& trained_on = predictor->info().training;
    if (trained_on.contains("gaze_model") && trained_on["gaze_model"] != gaze_identity)
      std::cerr << "gazedrop eval: note: the model was trained on the maps of gaze model "
                << trained_on["gaze_model"].get<std::string>() << ", evaluated on those of " << gaze_identity << "\n";
  }
  InterruptGuard interrupt;
  TrainingSetOptions so;
  so.variant = predictor->gaze_variant();
  so.spec = predictor->info().input;
  so.threads = a.threads;
  so.train_frames = false;
  so.estimated = estimated;  // the frames' dropout maps of the estimated variant
  Progress prep("preparing", 1);
  TrainingSet data = TrainingSet::open(
      a.dataset, so, warnings,
      [&](long d, long t) {
        prep.set_total(t);
        prep.update(d);
      },
      &InterruptGuard::flag());
  prep.finish();
  if (data.cancelled()) return exit_failed;
  if (!warnings.empty()) print_problems(warnings);
  const PreparedFrames& frames = data.frames();
  std::vector<std::size_t> idx(frames.size());
  for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = i;
  std::vector<FramePrediction> out(idx.size());
  // In chunks, for progress and a prompt Ctrl-C.
  Progress progress("evaluating", static_cast<long>(idx.size()));
  const std::size_t chunk = 256;
  for (std::size_t at = 0; at < idx.size(); at += chunk) {
    std::size_t n = std::min(chunk, idx.size() - at);
    predictor->predict_prepared(frames, std::span(idx).subspan(at, n), std::span(out).subspan(at, n),
                                &InterruptGuard::flag());
    if (InterruptGuard::flag()) return exit_failed;
    progress.update(static_cast<long>(at + n));
  }
  progress.finish();
  std::map<std::string, Tally> tracks;
  Tally seen, unseen;
  for (std::size_t i = 0; i < idx.size(); ++i) {
    const FrameRef& r = frames.refs()[i];
    const Drive& d = data.drive(r.drive);
    Tally& t = tracks[d.meta().track];
    t.split = r.split == SampleSplit::test ? "unseen" : "seen";
    t.add(out[i], r.steering);
    t.pairings.insert(d.meta().gaze ? d.meta().gaze->pairing : "none");
    t.origins.insert(steering_origin(d.meta()));
  }
  // Unseen drives the model was trained on (by content: a renamed copy is found too) are not unseen.
  std::vector<std::string> trained_on;
  const json& recorded = predictor->info().training;
  if (recorded.contains("drives") && recorded["drives"].is_array())
    for (const DriveInput& in : data.inputs()) {
      if (in.track_split != TrackSplit::unseen) continue;
      const std::string hash = drive_content_hash(*in.drive);
      for (const json& t : recorded["drives"])
        if (t.is_object() && t.value("hash", "") == hash) {
          trained_on.push_back(in.drive->folder_name());
          std::cerr << "gazedrop eval: warning: " << in.drive->folder_name()
                    << " is on an unseen track but the model was trained on it (as " << t.value("name", "?")
                    << "): its frames are not unseen\n";
          break;
        }
    }
  for (auto& [name, t] : tracks) (t.split == "seen" ? seen : unseen).add(t);
  const nn::DrivingModelInfo& info = predictor->info();
  if (a.json) {
    json tj = json::object();
    for (auto& [name, t] : tracks) tj[name] = t.to_json();
    json j = {{"model", a.model},
              {"variant", nn::to_string(info.variant)},
              {"dp", info.dp},
              {"mc_T", a.mc},
              {"test_gaze", nn::to_string(predictor->gaze_variant())},
              {"gaze_model", gaze_identity},
              {"tracks", tj},
              {"seen", seen.to_json()},
              {"unseen", unseen.to_json()},
              {"unseen_drives_trained_on", trained_on}};
    std::cout << j.dump(2) << "\n";
    return exit_ok;
  }
  std::cout << "eval " << a.dataset << " with " << a.model << " (" << nn::to_string(info.variant) << " dropout, dp "
            << shortest(info.dp) << "), test gaze " << nn::to_string(predictor->gaze_variant())
            << (a.mc > 0 ? ", MC T=" + std::to_string(a.mc) : ", no MC (--mc T)") << "\n\n";
  std::printf("%-8s %-7s %7s %9s %9s %12s %9s %8s %9s  %s\n", "track", "split", "frames", "MAE deg", "MC MAE",
              "MC var deg2", "drop", "no gaze", "zero MAE", "gaze");
  auto row = [](const std::string& name, const Tally& t) {
    auto f = [](double v, int d) { return std::isfinite(v) ? fixed(v, d) : std::string("n/a"); };
    std::printf("%-8s %-7s %7ld %9s %9s %12s %9s %8ld %9s  %s\n", name.c_str(), t.split.c_str(), t.frames,
                f(t.mae(), 4).c_str(), f(t.mc_mae(), 4).c_str(), f(t.var(), 5).c_str(), f(t.drop_rate(), 3).c_str(),
                t.no_gaze, f(t.zero_mae(), 4).c_str(), t.pairing().c_str());
  };
  std::fflush(stdout);
  for (auto& [name, t] : tracks) row(name, t);
  seen.split = "";
  unseen.split = "";
  row("seen", seen);
  row("unseen", unseen);
  std::cout
      << "\nSeen tracks are evaluated on their validation frames (the held-out trial, or the last 15% of each drive),\n"
         "unseen tracks on all their frames; frames in exclude segments are left out. MAE of the deterministic\n"
         "prediction (F*K), MC MAE of the mean of T passes, MC var the mean population variance; zero MAE is the\n"
         "trivial baseline of always steering 0 deg (the mean |steering|). gaze: how the drives' gaze was paired\n"
         "with their frames (recorded with them, or synthetic: laid over them from another recording).\n";
  std::cout << "Steering is the road-wheel angle in degrees";
  std::string converted;
  for (auto& [name, t] : tracks)
    for (const auto& o : t.origins)
      if (!o.empty()) converted += (converted.empty() ? "" : "; ") + name + ": " + o;
  std::cout << (converted.empty() ? " as recorded.\n" : ", converted on import (" + converted + ").\n");
  if (!trained_on.empty())
    std::cout << "\nwarning: the model was trained on " << trained_on.size()
              << " of the unseen drives (see above): their MAE is not an unseen one\n";
  return exit_ok;
}

}  // namespace

void add_eval_command(CLI::App& app, CommandTable& table) {
  auto a = std::make_shared<EvalArgs>();
  CLI::App* sub =
      app.add_subcommand("eval", "Evaluate a driving model per track and for seen/unseen tracks (read-only)");
  sub->add_option("DATASET", a->dataset, "A dataset folder (or one drive)")->required();
  sub->add_option("--model", a->model, "The model file (.gdm)")->required();
  sub->add_option("--mc", a->mc, "MC dropout passes T per frame (0 = none, the default; the paper uses 50)")
      ->check(CLI::Range(0, 1000));
  sub->add_option("--test-gaze", a->test_gaze,
                  "Gaze source at test time (default: the model's variant): uniform, real, "
                  "estimated (the gaze network's maps: cached by `gazedrop gaze estimate`, else computed), blob");
  sub->add_option("--gaze-model", a->gaze_model,
                  "With estimated test gaze: the gaze model whose maps to use, cached or computed (default: the "
                  "dataset's gaze_model, else the newest cache)");
  sub->add_option("--threads", a->threads, "Threads (default 2)")->check(CLI::Range(1, 64));
  sub->add_flag("--json", a->json, "Print one JSON object");
  table.add(sub, [a] { return guarded([&] { return run_eval(*a); }); });
}

}  // namespace gd::app
