// `gazedrop drive`: closed-loop evaluation in the simulator. A model (or a reference policy) steers
// the car from the frames it sees over episodes of --km on one track, the expert giving the
// follow/overtake command; prints the paper's Table 2. See docs/closed-loop.md.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "app/command_table.hpp"
#include "app/episode_recorder.hpp"
#include "app/interrupt.hpp"
#include "app/model_policy.hpp"
#include "core/util/format.hpp"
#include "core/util/fs.hpp"

namespace gd::app {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

namespace {

struct DriveArgs {
  std::string model, policy, track = "T3", traffic = "light", record, gaze_model, test_gaze;
  double km = 2, fps = 20;
  int episodes = 1, mc = 0, threads = 2;
  std::uint64_t seed = 1;
  bool json = false, force = false;
  std::string command_line;
};

ordered_json summary_json(const sim::ClosedLoopSummary& s) {
  auto num = [](double v) { return std::isfinite(v) ? ordered_json(v) : ordered_json(nullptr); };
  return {{"episodes", s.episodes},
          {"km", s.km},
          {"infractions", s.infractions},
          {"by_kind", {{"lane", s.lane}, {"off_road", s.off_road}, {"collision", s.collision}}},
          {"overtakes_started", s.overtakes_started},
          {"overtakes_succeeded", s.overtakes_succeeded},
          {"overtakes_unfinished", s.overtakes_unfinished},
          {"overtake_success", num(s.overtake_success)},
          {"mean_distance_to_first_infraction_m", s.mean_distance_to_first},
          {"mean_distance_between_infractions_m", s.mean_distance_between},
          {"between_is_lower_bound", s.between_is_lower_bound},
          {"infractions_per_km", s.infractions_per_km}};
}

void print_table(const DriveArgs& a, const std::string& who, const std::vector<sim::EpisodeResult>& eps,
                 const sim::ClosedLoopSummary& s) {
  std::cout << "drive " << a.track << " with " << who << ": " << eps.size() << " episode"
            << (eps.size() == 1 ? "" : "s") << " of " << shortest(a.km) << " km, " << a.traffic << " traffic, seed "
            << a.seed << "\n\n";
  std::printf("%-8s %9s %8s %12s %6s %9s %10s %10s\n", "episode", "start m", "km", "infractions", "lane", "off-road",
              "collision", "overtakes");
  for (const auto& e : eps) {
    long lane = 0, off = 0, col = 0;
    for (const auto& i : e.infractions) {
      lane += i.kind == sim::InfractionKind::lane;
      off += i.kind == sim::InfractionKind::off_road;
      col += i.kind == sim::InfractionKind::collision;
    }
    std::printf("%-8d %9.0f %8.3f %12zu %6ld %9ld %10ld %7d/%-2d\n", e.episode + 1, e.start_s, e.distance / 1000,
                e.infractions.size(), lane, off, col, e.overtakes_succeeded, e.overtakes_started);
  }
  const int finished = s.overtakes_started - s.overtakes_unfinished;
  const std::string success = finished > 0 ? fixed(100 * s.overtake_success, 1) + "%" : std::string("n/a");
  std::cout << "\nTable 2 (closed loop)\n"
            << "  overtake success rate                   " << success << " (" << s.overtakes_succeeded << " of "
            << finished
            << (s.overtakes_unfinished > 0 ? ", " + std::to_string(s.overtakes_unfinished) + " unfinished" : "")
            << ")\n"
            << "  mean distance from start w/o infraction " << fixed(s.mean_distance_to_first, 0) << " m\n"
            << "  mean distance between infractions       " << (s.between_is_lower_bound ? ">= " : "")
            << fixed(s.mean_distance_between, 0) << " m\n"
            << "  infractions per km                      " << fixed(s.infractions_per_km, 3) << " (lane " << s.lane
            << ", off-road " << s.off_road << ", collision " << s.collision << " in " << fixed(s.km, 2) << " km)\n";
}

int run_drive(const DriveArgs& a) {
  if (a.model.empty() == a.policy.empty())
    throw InputError("", 0, "--model/--policy", "expected exactly one of --model MODEL and --policy expert|zero");
  auto traffic = sim::traffic_density_from_string(a.traffic);
  if (!traffic) throw InputError("", 0, "--traffic", "expected none, light or dense, found '" + a.traffic + "'");
  sim::ClosedLoopConfig c;
  c.track = a.track;
  c.km = a.km;
  c.episodes = a.episodes;
  c.traffic = *traffic;
  c.seed = a.seed;
  c.fps = a.fps;

  std::unique_ptr<ModelPolicy> model;
  sim::SteeringPolicy policy;
  std::string who;
  if (!a.model.empty()) {
    PredictionSettings ps;
    ps.mc_passes = a.mc;
    ps.threads = a.threads;
    ps.batch = 1;
    if (!a.test_gaze.empty()) {
      ps.test_gaze = nn::parse_dropout_variant(a.test_gaze);
      if (!ps.test_gaze)
        throw InputError("", 0, "--test-gaze",
                         "expected uniform, real, estimated or blob, found '" + a.test_gaze + "'");
    }
    Problems warnings;
    auto predictor = load_predictor(a.model, ps, &warnings);
    if (!warnings.empty()) print_problems(warnings);
    std::unique_ptr<nn::GazeEstimator> estimator;
    if (predictor->gaze_variant() == nn::DropoutVariant::estimated) {
      if (a.gaze_model.empty())
        throw InputError("", 0, "--gaze-model",
                         "expected the gaze network that estimates the gaze maps of the estimated variant");
      estimator = std::make_unique<nn::GazeEstimator>(a.gaze_model, 1, 1);
    }
    who = a.model + " (" + std::string(nn::to_string(predictor->info().variant)) + " dropout, dp " +
          shortest(predictor->info().dp) + ", test gaze " + std::string(nn::to_string(predictor->gaze_variant())) +
          (a.mc > 0 ? ", MC mean of " + std::to_string(a.mc) : "") + ")";
    model = std::make_unique<ModelPolicy>(std::move(predictor), std::move(estimator));
    policy = model->policy();
    c.eye_tracker = model->needs_eye_tracker();
  } else if (a.policy == "expert") {
    policy = sim::expert_policy();
    who = "the expert";
  } else if (a.policy == "zero") {
    policy = sim::zero_policy();
    who = "always straight (zero)";
  } else {
    throw InputError("", 0, "--policy", "expected expert or zero, found '" + a.policy + "'");
  }
  sim::validate(c);  // before --record makes a folder
  if (!a.record.empty()) {
    c.eye_tracker = true;  // the recorded drive carries gaze; it does not change the driving
    const fs::path out(a.record);
    if (fs::exists(out) && !fs::is_empty(out) && !a.force)
      throw InputError(a.record, 0, "--record", "expected a new or empty folder, found one with files (use --force)");
    fs::create_directories(out);
  }

  InterruptGuard interrupt;
  Progress progress("driving", std::lround(a.km * 1000) * a.episodes);
  std::vector<sim::EpisodeResult> episodes;
  for (int e = 0; e < a.episodes; ++e) {
    std::unique_ptr<EpisodeRecorder> recorder;
    if (!a.record.empty())
      recorder = std::make_unique<EpisodeRecorder>(
          fs::path(a.record) / episode_name(a.track, e),
          RecordingInfo{a.command_line, a.model.empty() ? a.policy : a.model, a.traffic}, c, e, model.get(), a.force);
    std::vector<GazeSample> gaze;
    auto observe = [&](const sim::EpisodeResult& r, const sim::ClosedLoopFrame& f) {
      if (InterruptGuard::flag()) throw InputError("", 0, "", "interrupted");
      if (recorder) recorder->frame(f);
      if (r.frames % 20 == 0)
        progress.update(std::lround(a.km * 1000) * e + std::lround(r.distance), "episode " + std::to_string(e + 1));
    };
    episodes.push_back(sim::run_episode(c, e, policy, observe, recorder ? &gaze : nullptr));
    if (recorder) recorder->finish(std::move(gaze));
  }
  progress.finish();
  const sim::ClosedLoopSummary s = sim::summarise(episodes);
  if (a.json) {
    ordered_json eps = ordered_json::array();
    for (const auto& e : episodes) {
      ordered_json inf = ordered_json::array();
      for (const auto& i : e.infractions)
        inf.push_back({{"kind", to_string(i.kind)},
                       {"frame", i.frame},
                       {"distance_m", i.distance},
                       {"during_overtake", i.during_overtake}});
      eps.push_back({{"episode", e.episode + 1},
                     {"start_s_m", e.start_s},
                     {"distance_m", e.distance},
                     {"frames", e.frames},
                     {"overtakes_started", e.overtakes_started},
                     {"overtakes_succeeded", e.overtakes_succeeded},
                     {"overtakes_unfinished", e.overtakes_unfinished},
                     {"distance_without_infraction_m", e.distance_without_infraction()},
                     {"infractions", inf}});
    }
    ordered_json j = {{"track", a.track},     {"policy", a.model.empty() ? a.policy : "model"},
                      {"model", a.model},     {"km", a.km},
                      {"traffic", a.traffic}, {"seed", a.seed},
                      {"mc_T", a.mc},         {"lane_threshold_m", c.lane_threshold},
                      {"episodes", eps},      {"summary", summary_json(s)}};
    if (!a.record.empty()) j["record"] = a.record;
    std::cout << j.dump(2) << "\n";
  } else {
    print_table(a, who, episodes, s);
    if (!a.record.empty()) std::cout << "\nrecorded " << episodes.size() << " drive(s) in " << a.record << "\n";
  }
  return exit_ok;
}

}  // namespace

void add_drive_command(CLI::App& app, CommandTable& table) {
  auto a = std::make_shared<DriveArgs>();
  CLI::App* sub = app.add_subcommand(
      "drive", "Closed-loop evaluation: a model steers the simulated car; prints the paper's Table 2");
  sub->add_option("--model", a->model, "The driving model (.gdm) that steers");
  sub->add_option("--policy", a->policy, "A reference policy instead of a model: expert or zero (always straight)");
  sub->add_option("--track", a->track, "Track: T1..T5 (default T3, unseen)");
  sub->add_option("--km", a->km, "Episode length along the road, km (default 2)")->check(kFinite);
  sub->add_option("--episodes", a->episodes, "Episodes, each from its own start (default 1)")
      ->check(CLI::Range(1, 1000));
  sub->add_option("--traffic", a->traffic, "none, light (default) or dense");
  sub->add_option("--seed", a->seed, "Seed of the start locations, traffic, expert and gaze (default 1)")
      ->check(kNotNegative);
  sub->add_option("--mc", a->mc, "Steer by the mean of T MC dropout passes (default 0: deterministic)")
      ->check(CLI::Range(0, 1000));
  sub->add_option("--test-gaze", a->test_gaze, "Gaze source at test time (default: the model's variant)");
  sub->add_option("--gaze-model", a->gaze_model, "The gaze network for the estimated variant");
  sub->add_option("--fps", a->fps, "Frames per second (default 20; must divide 600)")->check(kFinite);
  sub->add_option("--threads", a->threads, "Threads (default 2)")->check(CLI::Range(1, 64));
  sub->add_option("--record", a->record, "Write each episode as a drive folder into this folder");
  sub->add_flag("--force", a->force, "With --record: write into a folder that has files");
  sub->add_flag("--json", a->json, "Print one JSON object");
  table.add(sub, [a, sub] {
    a->command_line = command_line_of(*sub, {"--record", "--force"});
    return guarded([&] { return run_drive(*a); });
  });
}

}  // namespace gd::app
