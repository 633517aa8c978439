#include "app/report/report_runner.hpp"

#include <chrono>
#include <cmath>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>

#include "app/cli_support.hpp"
#include "app/report/report_closed_loop.hpp"
#include "app/report/report_dagger.hpp"
#include "app/report/report_eval.hpp"
#include "core/gaze/estimated_gaze.hpp"
#include "core/gaze/gaze_eval.hpp"
#include "core/input/gaze_provider.hpp"
#include "core/sim/sim_drive.hpp"
#include "core/train/gaze_trainer.hpp"
#include "core/train/trainer.hpp"
#include "core/util/format.hpp"
#include "core/util/fs.hpp"
#include "core/util/json_parse.hpp"

namespace gd::app {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// A validation MAE above this share of always steering 0 means a network that learnt a constant.
constexpr double kNearZeroBaseline = 0.9;

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

json plan_json(const ReportPlan& p) {
  json dps = p.dp_sweep, seeds = p.seeds;
  return {{"name", p.name},
          {"sim",
           {{"tracks", p.sim.tracks},
            {"trials", p.sim.trials},
            {"seconds", p.sim.seconds},
            {"fps", p.sim.fps},
            {"recovery", p.sim.recovery},
            {"seed", p.sim.seed}}},
          {"seeds", seeds},
          {"dp_sweep", dps},
          {"gaze_dp", p.gaze_dp},
          {"uniform_dp", p.uniform_dp},
          {"matched_uniform_dp", p.matched_uniform_dp},
          {"epochs", p.epochs},
          {"mc_passes", p.mc_passes},
          {"mc_stride", p.mc_stride},
          {"gaze_epochs", p.gaze_epochs},
          {"gaze_frame_stride", p.gaze_frame_stride},
          {"blob", p.blob},
          {"matched_uniform", p.matched_uniform},
          {"overtake_from_follow", p.overtake_from_follow},
          {"dagger",
           {{"rounds", p.dagger.rounds},
            {"km", p.dagger.km},
            {"episodes", p.dagger.episodes},
            {"traffic", p.dagger.traffic}}},
          {"gaze_gan", p.gaze_gan},
          {"closed_loop_km", p.closed_loop_km},
          {"closed_loop_episodes", p.closed_loop_episodes},
          {"closed_loop_traffic", p.closed_loop_traffic}};
}

class Runner {
 public:
  Runner(const ReportInputs& in, const ReportLog& log, const std::atomic<bool>* cancel)
      : in_(in), log_(log), cancel_(cancel), file_(in.out / "results.json") {}

  json run() {
    open_results();
    const auto started = std::chrono::steady_clock::now();
    const double before = r_.value("seconds", 0.0);
    try {
      step("data", [&] { data(); });
      step("gaze_network", [&] { gaze_network(); });
      step("table1", [&] { table1(); });
      runs();
      cross();
      closed_loop();
      r_["finished"] = true;
    } catch (const Interrupted&) {
      r_["interrupted"] = true;
    }
    r_["seconds"] = before + seconds_since(started);
    save();
    return r_;
  }

 private:
  struct Interrupted {};

  const ReportInputs& in_;
  const ReportLog& log_;
  const std::atomic<bool>* cancel_;
  fs::path file_;
  json r_;
  fs::path dataset_;
  bool simulated_ = false;
  std::map<nn::DropoutVariant, std::unique_ptr<TrainingSet>> sets_;
  EstimatedMapFn estimated_;
  std::string gaze_identity_;

  void check_cancel() const {
    if (cancel_ && *cancel_) throw Interrupted{};
  }
  void save() { atomic_write_file(file_, r_.dump(1) + "\n"); }
  fs::path model_path(const std::string& id) const { return in_.out / "models" / (id + ".gdm"); }

  // A report writes only into a new or empty folder or a report's own: never over a user's files,
  // never into a dataset (its drives, dataset.json and models are the user's).
  void refuse_foreign_out() const {
    std::error_code ec;
    const fs::path out = fs::weakly_canonical(fs::absolute(in_.out), ec);
    if (in_.dataset) {
      const fs::path data = fs::weakly_canonical(fs::absolute(*in_.dataset), ec);
      const fs::path rel = out.lexically_relative(data);
      if (!rel.empty() && *rel.begin() != "..")
        throw InputError(in_.out.string(), 0, "--out",
                         "expected a folder outside the dataset " + in_.dataset->string() +
                             ", found one inside it: a report never writes into a dataset");
    }
    if (is_dataset_folder(in_.out))
      throw InputError(
          in_.out.string(), 0, "--out",
          "expected a new or empty folder, or a report's, found a dataset: a report never writes into one");
    if (!fs::exists(file_, ec) && fs::is_directory(in_.out, ec) && !fs::is_empty(in_.out, ec))
      throw InputError(in_.out.string(), 0, "--out",
                       "expected a new or empty folder, or a report's (with results.json), found one with other files");
  }

  void open_results() {
    json settings = {{"plan", plan_json(in_.plan)},
                     {"dataset", in_.dataset ? json(fs::absolute(*in_.dataset).string()) : json(nullptr)},
                     {"gaze_model", in_.gaze_model ? json(fs::absolute(*in_.gaze_model).string()) : json(nullptr)}};
    std::error_code ec;
    refuse_foreign_out();
    if (fs::exists(file_, ec)) {
      json old = parse_json(read_file(file_, 256u << 20), file_.string());
      if (old.value("settings", json()) == settings) {
        r_ = std::move(old);
        r_.erase("interrupted");
        log_("resuming the report in " + in_.out.string() + " (" +
             std::to_string(r_.value("runs", json::object()).size()) + " models done)");
      } else if (!in_.force) {
        throw InputError(file_.string(), 0, "settings",
                         "expected the settings of this command, found a report made with other ones (use --force to "
                         "start again, or another --out)");
      }
    }
    if (r_.is_null()) r_ = {{"version", 1}, {"settings", settings}};
    r_["command"] = in_.command_line;
    fs::create_directories(in_.out / "models");
    save();
  }

  template <class F>
  void step(const std::string& name, F&& body) {
    if (r_.contains("done") && r_["done"].contains(name)) return;
    check_cancel();
    const auto t = std::chrono::steady_clock::now();
    body();
    r_["timing"][name] = r_.value("timing", json::object()).value(name, 0.0) + seconds_since(t);
    r_["done"][name] = true;
    save();
  }

  void data() {
    if (in_.dataset) {
      dataset_ = *in_.dataset;
      if (!is_dataset_folder(dataset_))
        throw InputError(dataset_.string(), 0, "", "expected a dataset folder (dataset.json and drives)");
      r_["data"] = {{"path", fs::absolute(dataset_).string()}, {"simulated", false}};
      return;
    }
    dataset_ = in_.out / "data";
    simulated_ = true;
    const SimPlan& p = in_.plan.sim;
    sim::DatasetSpec spec;
    spec.out = dataset_;
    spec.tracks = p.tracks;
    spec.trials = p.trials;
    spec.force = true;
    spec.drive.seconds = p.seconds;
    spec.drive.fps = p.fps;
    spec.drive.recovery = p.recovery;
    spec.drive.seed = p.seed;
    spec.png_compression = 1;  // a working copy: speed over size
    std::string tracks;
    for (const auto& t : p.tracks) tracks += (tracks.empty() ? "" : ",") + t;
    spec.source = "gazedrop sim --tracks " + tracks + " --trials " + std::to_string(p.trials) + " --seconds " +
                  shortest(p.seconds) + " --fps " + shortest(p.fps) + " --seed " + std::to_string(p.seed) +
                  " --recovery " + shortest(p.recovery) + " (gazedrop report)";
    log_("simulating " + std::to_string(p.tracks.size() * static_cast<std::size_t>(p.trials)) + " drives into " +
         dataset_.string());
    auto drives = sim::generate_dataset(spec, [&](const std::string&, long, long) { check_cancel(); });
    long frames = 0;
    for (const auto& d : drives) frames += d.frames;
    r_["data"] = {{"path", fs::absolute(dataset_).string()},
                  {"simulated", true},
                  {"frames", frames},
                  {"drives", drives.size()},
                  {"command", spec.source}};
  }

  // After a resume the dataset is known from the results.
  void ensure_dataset() {
    if (!dataset_.empty()) return;
    dataset_ = r_["data"]["path"].get<std::string>();
    simulated_ = r_["data"]["simulated"].get<bool>();
  }

  void gaze_network() {
    ensure_dataset();
    if (in_.gaze_model) {
      require_usable_gaze_model(*in_.gaze_model, "--gaze-model");
      r_["gaze_network"] = {{"model", fs::absolute(*in_.gaze_model).string()}, {"trained", false}};
      return;
    }
    GazeTrainOptions o;
    o.epochs = in_.plan.gaze_epochs;
    o.frame_stride = in_.plan.gaze_frame_stride;
    o.gan = in_.plan.gaze_gan;
    o.threads = in_.plan.threads;
    o.out = in_.out / "models" / "gaze.gdm";
    Problems problems;
    log_("training the gaze network (" + std::to_string(o.epochs) + " epochs) on the seen tracks");
    GazeTrainingData data = GazeTrainingData::open(dataset_, o.config, {}, problems, nullptr, cancel_, o.threads);
    check_cancel();
    if (data.train().empty()) {
      r_["gaze_network"] = {{"skipped", "no seen frame has recorded gaze: no real or estimated gaze experiments"}};
      return;
    }
    GazeTrainResult g = train_gaze_network(
        data, o,
        [&](const GazeTrainProgress& p) {
          if (p.epoch_end)
            log_("  gaze network epoch " + std::to_string(p.epoch) + "/" + std::to_string(p.epochs) + ": val KL " +
                 fixed(p.val_kl, 3) + ", CC " + fixed(p.val_cc, 3));
        },
        cancel_);
    check_cancel();
    auto num = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
    r_["gaze_network"] = {{"model", fs::absolute(o.out).string()},
                          {"trained", true},
                          {"epochs", o.epochs},
                          {"gan", o.gan},
                          {"train_frames", g.train_frames},
                          {"val_frames", g.val_frames},
                          {"best_epoch", g.best_epoch},
                          {"val_kl", num(g.best_val_kl)},
                          {"val_cc", num(g.best_val_cc)},
                          {"blob_val_kl", num(g.blob_val_kl)},
                          {"blob_val_cc", num(g.blob_val_cc)},
                          {"seconds", g.seconds}};
  }

  std::optional<fs::path> gaze_model() const {
    const json& g = r_["gaze_network"];
    if (!g.contains("model")) return std::nullopt;
    return fs::path(g["model"].get<std::string>());
  }

  void table1() {
    ensure_dataset();
    auto model = gaze_model();
    if (!model) {
      r_["table1"] = {{"skipped", r_["gaze_network"].value("skipped", std::string("no gaze network"))}};
      return;
    }
    Problems problems;
    Dataset ds = Dataset::open(dataset_, problems);
    GazeEvalOptions o;
    o.gaze_model = *model;
    log_("Table 1: the estimated gaze maps and the centre blob against the real gaze");
    GazeEvalResult g = evaluate_gaze(ds.drive_dirs(), &ds, o, [&](long, long, const std::string&) { check_cancel(); });
    auto group = [](const GazeEvalGroup& e) {
      auto opt = [](std::optional<double> v) { return v ? json(*v) : json(nullptr); };
      return json{{"frames", e.frames_with_gaze},
                  {"blob_kl", opt(e.blob.kl())},
                  {"blob_cc", opt(e.blob.cc())},
                  {"est_kl", opt(e.estimated.kl())},
                  {"est_cc", opt(e.estimated.cc())}};
    };
    json tracks = json::object();
    for (const auto& t : g.tracks) {
      tracks[t.name] = group(t.result);
      tracks[t.name]["split"] = to_string(t.split);
    }
    r_["table1"] = {{"tracks", tracks}, {"seen", group(g.seen)}, {"unseen", group(g.unseen)}};
  }

  TrainingSetOptions set_options(nn::DropoutVariant v) {
    TrainingSetOptions so;
    so.variant = v;
    so.threads = in_.plan.threads;
    if (v == nn::DropoutVariant::estimated) {
      if (estimated_ == nullptr) {
        EstimatedMaps maps = estimated_maps_for(dataset_, gaze_model(), false);
        if (!maps.note.empty()) std::cerr << "gazedrop: " << maps.note << "\n";
        gaze_identity_ = maps.identity;
        estimated_ = std::move(maps.fn);
      }
      so.estimated = estimated_;
    }
    return so;
  }

  const TrainingSet& set(nn::DropoutVariant v) {
    auto& s = sets_[v];
    if (s) return *s;
    const TrainingSetOptions so = set_options(v);
    log_("preparing the frames with " + std::string(nn::to_string(v)) + " gaze maps");
    Problems problems;
    s = std::make_unique<TrainingSet>(TrainingSet::open(dataset_, so, problems, nullptr, cancel_));
    check_cancel();
    return *s;
  }

  std::vector<std::string> tracks_of(TrackSplit split) const {
    Problems problems;
    Dataset ds = Dataset::open(dataset_, problems);
    std::vector<std::string> out;
    for (const auto& t : in_.plan.sim.tracks)
      if (ds.split_of(t) == split) out.push_back(t);
    return out;
  }

  // DAgger after the first training (report_dagger.hpp): each round the model drives the seen tracks,
  // and the model is trained again, by the same recipe from scratch, on the dataset plus every drive
  // recorded so far. The first model stays beside it as <id>_r0.gdm for the comparison.
  json dagger(const RunSpec& spec, const TrainOptions& o) {
    json rounds = json::array();
    if (in_.plan.dagger.rounds == 0 || !simulated_) return rounds;
    const std::string id = spec.id();
    fs::copy_file(o.out, model_path(id + "_r0"), fs::copy_options::overwrite_existing);
    const auto gm = gaze_model();
    std::vector<fs::path> recorded;
    const std::vector<std::string> seen = tracks_of(TrackSplit::seen);
    for (int k = 1; k <= in_.plan.dagger.rounds; ++k) {
      ClosedLoopPlan rec;
      rec.tracks = seen;
      rec.traffic = in_.plan.dagger.traffic;
      rec.km = in_.plan.dagger.km;
      rec.episodes = in_.plan.dagger.episodes;
      rec.seed = 1000 * spec.seed + static_cast<std::uint64_t>(k);
      rec.threads = in_.plan.threads;
      const auto t = std::chrono::steady_clock::now();
      std::vector<fs::path> drives;
      try {
        drives = record_on_policy(o.out, gm ? *gm : fs::path(), rec,
                                  in_.out / "dagger" / id / ("round" + std::to_string(k)), cancel_);
      } catch (const InputError&) {
        check_cancel();
        throw;
      }
      recorded.insert(recorded.end(), drives.begin(), drives.end());
      TrainingSetOptions so = set_options(spec.variant);
      so.test_frames = false;
      so.aggregated = recorded;
      Problems problems;
      TrainingSet data = TrainingSet::open(dataset_, so, problems, nullptr, cancel_);
      check_cancel();
      const double record_s = seconds_since(t);
      TrainResult tr = train_driving_model(data, o, nullptr, cancel_);
      check_cancel();
      long frames = 0;
      for (const auto& r : data.frames().refs()) frames += r.split == SampleSplit::train;
      rounds.push_back(
          {{"round", k},
           {"recorded_drives", drives.size()},
           {"train_frames", frames},
           {"follow_val_mae", std::isfinite(tr.follow.best_val_mae) ? json(tr.follow.best_val_mae) : json(nullptr)},
           {"record_seconds", record_s},
           {"train_seconds", seconds_since(t) - record_s}});
      log_("  DAgger round " + std::to_string(k) + " of " + id + ": " + std::to_string(drives.size()) +
           " drives recorded on the seen tracks, retrained on " + std::to_string(frames) + " frames (" +
           fixed(seconds_since(t), 0) + " s)");
    }
    return rounds;
  }

  // Why a variant cannot be trained on this dataset, or empty.
  std::string variant_missing(nn::DropoutVariant v) {
    if (v == nn::DropoutVariant::estimated && !gaze_model()) return "no gaze network (no recorded gaze to train one)";
    if (v == nn::DropoutVariant::real) {
      const PreparedFrames& f = set(v).frames();
      if (f.fallback_count() == static_cast<long>(f.size())) return "no frame has recorded gaze";
    }
    return "";
  }

  OpenLoopSettings open_loop() const {
    OpenLoopSettings s;
    s.mc_passes = in_.plan.mc_passes;
    s.mc_stride = in_.plan.mc_stride;
    s.threads = in_.plan.threads;
    return s;
  }

  void runs() {
    ensure_dataset();
    const auto specs = in_.plan.runs();
    const auto started = std::chrono::steady_clock::now();
    int done_now = 0, k = 0;
    for (const RunSpec& spec : specs) {
      ++k;
      const std::string id = spec.id();
      if (r_.contains("runs") && r_["runs"].contains(id)) continue;
      check_cancel();
      if (const std::string missing = variant_missing(spec.variant); !missing.empty()) {
        r_["runs"][id] = {
            {"variant", nn::to_string(spec.variant)}, {"dp", spec.dp}, {"seed", spec.seed}, {"skipped", missing}};
        continue;
      }
      const TrainingSet& data = set(spec.variant);
      const auto t = std::chrono::steady_clock::now();
      TrainOptions o;
      o.variant = spec.variant;
      o.dp = static_cast<float>(spec.dp);
      o.epochs = in_.plan.epochs;
      o.overtake_from_follow = in_.plan.overtake_from_follow;
      o.seed = spec.seed;
      o.threads = in_.plan.threads;
      o.out = model_path(id);
      o.gaze_model = spec.variant == nn::DropoutVariant::estimated ? gaze_identity_ : "";
      TrainResult tr = train_driving_model(data, o, nullptr, cancel_);
      check_cancel();
      const json rounds = dagger(spec, o);
      const double train_s = seconds_since(t);
      json e = evaluate_open_loop(o.out, data, open_loop(), cancel_);
      check_cancel();
      json run = {
          {"variant", nn::to_string(spec.variant)},
          {"dp", spec.dp},
          {"seed", spec.seed},
          {"model", o.out.string()},
          {"train_seconds", train_s},
          {"eval_seconds", seconds_since(t) - train_s},
          {"follow_val_mae", std::isfinite(tr.follow.best_val_mae) ? json(tr.follow.best_val_mae) : json(nullptr)},
          {"overtake_trained", tr.overtake.trained},
          {"eval", e}};
      if (!rounds.empty()) run["dagger"] = rounds;
      const json& seen = e["seen"];
      run["near_zero"] = seen["mae"].is_number() && seen["zero_mae"].is_number() &&
                         seen["mae"].get<double>() >= kNearZeroBaseline * seen["zero_mae"].get<double>();
      r_["runs"][id] = run;
      save();
      ++done_now;
      const double per = seconds_since(started) / done_now;
      auto mae = [](const json& j) {
        return j["mae"].is_number() ? fixed(j["mae"].get<double>(), 4) : std::string("n/a");
      };
      const double models_left_s = per * static_cast<double>(specs.size() - static_cast<std::size_t>(k));
      log_("[" + std::to_string(k) + "/" + std::to_string(specs.size()) + "] " + id + ": seen MAE " + mae(seen) +
           ", unseen MAE " + mae(e["unseen"]) + " deg (" + fixed(seconds_since(t), 0) + " s; models left ~" +
           fixed(models_left_s / 60, 0) + " min, the whole report ~" +
           fixed((models_left_s + closed_loop_estimate_s()) / 60, 0) + " min more)" +
           (run["near_zero"].get<bool>() ? "  warning: near the always-zero baseline" : ""));
    }
  }

  // The real-trained models driven by estimated gaze at test time (no eye tracker needed).
  void cross() {
    if (!gaze_model()) return;
    for (std::uint64_t seed : in_.plan.seeds) {
      const RunSpec spec{nn::DropoutVariant::real, in_.plan.gaze_dp, seed};
      const std::string id = spec.id() + "@estimated";
      if (r_.contains("cross") && r_["cross"].contains(id)) continue;
      if (!r_["runs"].contains(spec.id()) || r_["runs"][spec.id()].contains("skipped")) continue;
      check_cancel();
      OpenLoopSettings s = open_loop();
      s.test_gaze = nn::DropoutVariant::estimated;
      json e = evaluate_open_loop(model_path(spec.id()), set(nn::DropoutVariant::estimated), s, cancel_);
      check_cancel();
      r_["cross"][id] = {{"model", spec.id()}, {"test_gaze", "estimated"}, {"seed", seed}, {"eval", e}};
      save();
      log_("real-trained " + spec.id() + " with estimated test gaze: unseen MAE " +
           (e["unseen"]["mae"].is_number() ? fixed(e["unseen"]["mae"].get<double>(), 4) : std::string("n/a")));
    }
  }

  // What the closed loop will take, for the ETA: about 1.5 s of a model's driving per km on two cores
  // (rendering, the network, the gaze network for the estimated variant), per policy that is a model.
  double closed_loop_estimate_s() const {
    if (!simulated_) return 0;
    const double models = 3 * (in_.plan.dagger.rounds > 0 ? 2 : 1);
    const double km = in_.plan.closed_loop_km * in_.plan.closed_loop_episodes * 3 *
                      static_cast<double>(in_.plan.closed_loop_traffic.size() * in_.plan.seeds.size());
    return 1.5 * models * km;
  }

  void closed_loop() {
    if (!simulated_) {
      r_["closed_loop_skipped"] =
          "the dataset is not the simulator's: closed-loop driving needs the simulator's tracks";
      return;
    }
    const std::vector<std::string> unseen = tracks_of(TrackSplit::unseen);
    // A reference (expert, zero) or a method's model; with DAgger also its first model ("real@r0"),
    // to show what the rounds changed.
    struct Policy {
      std::string name;
      std::optional<nn::DropoutVariant> method;
      bool first_round = false;
    };
    std::vector<Policy> policies = {{"expert"}, {"zero"}};
    for (bool first_round : {false, true}) {
      if (first_round && in_.plan.dagger.rounds == 0) break;
      for (auto v : {nn::DropoutVariant::uniform, nn::DropoutVariant::real, nn::DropoutVariant::estimated})
        policies.push_back({std::string(nn::to_string(v)) + (first_round ? "@r0" : ""), v, first_round});
    }
    for (std::uint64_t seed : in_.plan.seeds)
      for (const std::string& traffic : in_.plan.closed_loop_traffic)
        for (const Policy& p : policies) {
          std::string policy = p.name, run_id;
          if (p.method) {
            const nn::DropoutVariant v = *p.method;
            run_id = RunSpec{v, v == nn::DropoutVariant::uniform ? in_.plan.uniform_dp : in_.plan.gaze_dp, seed}.id();
            if (!r_["runs"].contains(run_id) || r_["runs"][run_id].contains("skipped")) continue;
            policy = model_path(p.first_round ? run_id + "_r0" : run_id).string();
          }
          const std::string id = p.name + "|" + traffic + "|s" + std::to_string(seed);
          if (r_.contains("closed_loop") && r_["closed_loop"].contains(id)) continue;
          check_cancel();
          ClosedLoopPlan plan;
          plan.tracks = unseen;
          plan.traffic = traffic;
          plan.km = in_.plan.closed_loop_km;
          plan.episodes = in_.plan.closed_loop_episodes;
          plan.seed = seed;
          plan.threads = in_.plan.threads;
          const auto gm = gaze_model();
          json j;
          try {
            j = run_closed_loop_set(policy, gm ? *gm : fs::path(), plan, cancel_);
          } catch (const InputError&) {
            check_cancel();
            throw;
          }
          j["policy"] = p.name;
          j["run"] = run_id;
          j["traffic"] = traffic;
          j["seed"] = seed;
          r_["closed_loop"][id] = j;
          save();
          const json& s = j["summary"];
          log_("closed loop " + id + ": " + fixed(s["infractions_per_km"].get<double>(), 2) + " infractions/km, " +
               std::to_string(s["overtakes_succeeded"].get<int>()) + "/" +
               std::to_string(s["overtakes_started"].get<int>() - s["overtakes_unfinished"].get<int>()) +
               " overtakes (" + fixed(j["seconds"].get<double>(), 0) + " s)");
        }
  }
};

}  // namespace

json run_report(const ReportInputs& in, const ReportLog& log, const std::atomic<bool>* cancel) {
  return Runner(in, log, cancel).run();
}

}  // namespace gd::app
