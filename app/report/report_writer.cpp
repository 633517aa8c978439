#include "app/report/report_writer.hpp"

#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "app/report/paper_numbers.hpp"
#include "core/export/chart.hpp"
#include "core/export/export_style.hpp"
#include "core/util/format.hpp"
#include "core/util/fs.hpp"
#include "core/util/stats.hpp"

namespace gd::app {

namespace fs = std::filesystem;
using nlohmann::json;
using Variant = nn::DropoutVariant;

namespace {

double num(const json& j) { return j.is_number() ? j.get<double>() : NAN; }

// j[a][b]... or NaN.
double get(const json& j, std::initializer_list<const char*> path) {
  const json* at = &j;
  for (const char* k : path) {
    if (!at->is_object() || !at->contains(k)) return NAN;
    at = &(*at)[k];
  }
  return num(*at);
}

// One value per seed of the plan (NaN where the run is missing or was skipped).
std::vector<double> per_seed(const json& r, const ReportPlan& plan, Variant v, double dp,
                             std::initializer_list<const char*> path) {
  std::vector<double> out;
  for (auto s : plan.seeds) {
    const std::string id = RunSpec{v, dp, s}.id();
    out.push_back(r.contains("runs") && r["runs"].contains(id) ? get(r["runs"][id], path) : NAN);
  }
  return out;
}

std::string pm(const Spread& s, int decimals) {
  if (s.n == 0) return "n/a";
  std::string t = fixed(s.mean, decimals);
  if (s.n > 1) t += " ± " + fixed(s.sd, decimals);
  return t;
}
std::string range(const Spread& s, int decimals) {
  if (s.n < 2) return s.n == 1 ? "n=1" : "";
  return fixed(s.min, decimals) + "..." + fixed(s.max, decimals) + ", n=" + std::to_string(s.n);
}
std::string full(const std::vector<double>& v, int decimals) {
  const Spread s = spread(v);
  const std::string r = range(s, decimals);
  return pm(s, decimals) + (r.empty() ? "" : " (" + r + ")");
}
std::string percent(const std::vector<double>& changes) {
  const Spread s = spread(changes);
  if (s.n == 0) return "n/a";
  auto sg = [](double v) { return (v >= 0 ? "+" : "") + fixed(v, 1); };
  std::string t = sg(s.mean) + "%";
  if (s.n > 1)
    return t + " ± " + fixed(s.sd, 1) + " (" + sg(s.min) + "..." + sg(s.max) + ", n=" + std::to_string(s.n) + ")";
  return t + " (n=1)";
}
std::string signed_pct(double v) { return std::isfinite(v) ? (v >= 0 ? "+" : "") + fixed(v, 1) + "%" : "n/a"; }

void save_png(const fs::path& path, const cv::Mat& img) {
  std::vector<unsigned char> buf;
  cv::imencode(".png", img, buf);
  atomic_write_file(path, std::string_view(reinterpret_cast<const char*>(buf.data()), buf.size()));
}

struct Writer {
  const fs::path& out;
  const json& r;
  const ReportPlan& plan;
  std::ostringstream md;
  std::vector<std::string> claims;  // rows of the summary table

  std::string vname(Variant v) const { return std::string(nn::to_string(v)); }
  std::string label(Variant v, double dp) const { return vname(v) + " dp " + shortest(dp); }

  void claim(const std::string& what, const std::string& paper_figure, const std::string& here,
             const std::string& holds) {
    claims.push_back("| " + what + " | " + paper_figure + " | " + here + " | " + holds + " |");
  }

  void header(const ReportContext& c) {
    md << "# gazedrop report\n\n";
    md << "The experiments of Chen et al., *Gaze Training by Modulated Dropout Improves Imitation Learning* (IROS "
          "2019), run by `gazedrop report` (docs/report.md), with the paper's numbers beside them.\n\n";
    md << "- command: `" << r.value("command", std::string()) << "`\n";
    md << "- plan: `" << plan.name << "`; seeds ";
    for (std::size_t i = 0; i < plan.seeds.size(); ++i) md << (i ? ", " : "") << plan.seeds[i];
    md << " (every driving-model figure is a mean ± sd over these seeds, with the range); " << plan.epochs
       << " epochs per network; MC T = " << plan.mc_passes << " on every " << plan.mc_stride
       << "th evaluated frame (the deterministic MAE on every frame)\n";
    const json& d = r.value("data", json::object());
    md << "- dataset: " << d.value("path", std::string("?"));
    if (d.value("simulated", false))
      md << " (" << d.value("frames", 0L) << " frames in " << d.value("drives", 0L) << " drives: `"
         << d.value("command", std::string()) << "`)";
    md << "; seen tracks validate on their held-out trial, unseen tracks test on all their frames\n";
    md << "- build: " << c.build << "; written " << c.date << "\n";
    md << "- time taken: " << fixed(r.value("seconds", 0.0) / 60, 1) << " min";
    if (r.contains("timing")) {
      md << " (";
      bool first = true;
      for (auto& [k, v] : r["timing"].items()) {
        md << (first ? "" : ", ") << k << " " << fixed(num(v) / 60, 1) << " min";
        first = false;
      }
      md << ")";
    }
    md << "\n";
    if (!r.value("finished", false))
      md << "- **unfinished**: the report was stopped; run the same command again to resume it\n";
    md << "\n";
  }

  // Paired change of b against a, per seed, on a split's field.
  std::vector<double> change(Variant va, double dpa, Variant vb, double dpb, const char* split,
                             const char* field) const {
    return paired_percent_change(per_seed(r, plan, va, dpa, {"eval", split, field}),
                                 per_seed(r, plan, vb, dpb, {"eval", split, field}));
  }

  void dp_sweep() {
    md << "## 1. The drop probability sweep (the paper's Fig. 4)\n\n";
    md << "Deterministic steering MAE (deg) against dp, uniform and real-gaze-modulated dropout. ![dp "
          "sweep](dp_sweep.png)\n\n";
    md << "| dp | uniform seen | uniform unseen | real gaze seen | real gaze unseen | real vs uniform, unseen (paired) "
          "|\n|---|---|---|---|---|---|\n";
    LineChart chart{"Steering MAE against the drop probability (mean +- sd over seeds)", "dp", "MAE, deg", {}};
    ChartSeries us{"uniform, unseen", style::sky_blue, {}, {}, {}},
        rs{"real gaze, unseen", style::vermillion, {}, {}, {}};
    ChartSeries uss{"uniform, seen", style::blue, {}, {}, {}}, rss{"real gaze, seen", style::orange, {}, {}, {}};
    int below = 0, measured = 0;
    for (double dp : plan.dp_sweep) {
      auto u_seen = per_seed(r, plan, Variant::uniform, dp, {"eval", "seen", "mae"});
      auto u_un = per_seed(r, plan, Variant::uniform, dp, {"eval", "unseen", "mae"});
      auto g_seen = per_seed(r, plan, Variant::real, dp, {"eval", "seen", "mae"});
      auto g_un = per_seed(r, plan, Variant::real, dp, {"eval", "unseen", "mae"});
      auto ch = paired_percent_change(u_un, g_un);
      md << "| " << shortest(dp) << " | " << full(u_seen, 4) << " | " << full(u_un, 4) << " | " << full(g_seen, 4)
         << " | " << full(g_un, 4) << " | " << percent(ch) << " |\n";
      auto add = [&](ChartSeries& s, const std::vector<double>& v) {
        const Spread sp = spread(v);
        s.x.push_back(dp);
        s.y.push_back(sp.mean);
        s.err.push_back(sp.sd);
      };
      add(us, u_un), add(rs, g_un), add(uss, u_seen), add(rss, g_seen);
      const Spread c = spread(ch);
      if (c.n > 0) ++measured, below += c.mean < 0;
    }
    chart.series = {us, rs, uss, rss};
    save_png(out / "dp_sweep.png", render_line_chart(chart));
    md << "\n";
    claim("Fig. 4: gaze-modulated dropout below uniform on unseen tracks across dp", "below at every dp (curves)",
          std::to_string(below) + " of " + std::to_string(measured) + " dp values below (mean of paired seeds)",
          measured == 0       ? "not measured"
          : below == measured ? "holds"
          : below == 0        ? "does not hold"
                              : "holds at some dp only");
  }

  struct Method {
    Variant v;
    double dp;
    std::string name;
  };
  std::vector<Method> methods() const {
    return {{Variant::uniform, plan.uniform_dp, "uniform"},
            {Variant::real, plan.gaze_dp, "real gaze"},
            {Variant::estimated, plan.gaze_dp, "estimated gaze"},
            {Variant::blob, plan.gaze_dp, "centre blob"}};
  }

  void methods_table() {
    md << "## 2. The methods at their chosen dp\n\n";
    md << "MAE (deg) of the deterministic prediction (every frame) and of the mean of " << plan.mc_passes
       << " MC passes (every " << plan.mc_stride
       << "th frame; `det.` the deterministic MAE of the same frames), and the "
       << "paired change of the unseen deterministic MAE against uniform dropout. ![methods](methods_mae.png)\n\n";
    md << "| method | seen MAE | seen MC-mean MAE (det.) | unseen MAE | unseen MC-mean MAE (det.) | drop rate | vs "
          "uniform, unseen | paper |\n|---|---|---|---|---|---|---|---|\n";
    BarChart chart{"Steering MAE by method (bars: mean, whiskers: sd, dots: seeds)", "MAE, deg", {}, {}};
    BarGroup seen{"seen", style::sky_blue, {}, {}, {}}, unseen{"unseen", style::vermillion, {}, {}, {}};
    for (const Method& m : methods()) {
      auto s = per_seed(r, plan, m.v, m.dp, {"eval", "seen", "mae"});
      auto u = per_seed(r, plan, m.v, m.dp, {"eval", "unseen", "mae"});
      auto ch = change(Variant::uniform, plan.uniform_dp, m.v, m.dp, "unseen", "mae");
      const std::string paper_fig = m.v == Variant::real        ? signed_pct(paper::real_vs_uniform_mae)
                                    : m.v == Variant::estimated ? signed_pct(paper::estimated_vs_uniform_mae)
                                                                : "";
      md << "| " << label(m.v, m.dp) << " | " << full(s, 4) << " | "
         << pm(spread(per_seed(r, plan, m.v, m.dp, {"eval", "seen", "mc_mae"})), 4) << " ("
         << pm(spread(per_seed(r, plan, m.v, m.dp, {"eval", "seen", "mc_det_mae"})), 4) << ") | " << full(u, 4) << " | "
         << pm(spread(per_seed(r, plan, m.v, m.dp, {"eval", "unseen", "mc_mae"})), 4) << " ("
         << pm(spread(per_seed(r, plan, m.v, m.dp, {"eval", "unseen", "mc_det_mae"})), 4) << ") | "
         << pm(spread(per_seed(r, plan, m.v, m.dp, {"eval", "unseen", "drop_rate"})), 3) << " | "
         << (m.v == Variant::uniform ? "" : percent(ch)) << " | " << paper_fig << " |\n";
      chart.categories.push_back(label(m.v, m.dp));
      for (auto [grp, v] : {std::pair{&seen, &s}, std::pair{&unseen, &u}}) {
        const Spread sp = spread(*v);
        grp->mean.push_back(sp.mean);
        grp->err.push_back(sp.sd);
        grp->points.push_back(*v);
      }
      if (m.v == Variant::real || m.v == Variant::estimated)
        claim(std::string(m.v == Variant::real ? "real" : "estimated") +
                  " gaze dropout lowers the unseen MAE against uniform",
              paper_fig, percent(ch), verdict(ch, true));
    }
    // The real-trained models driven by estimated gaze.
    std::vector<double> cross_u, cross_ch;
    for (std::size_t i = 0; i < plan.seeds.size(); ++i) {
      const std::string id = RunSpec{Variant::real, plan.gaze_dp, plan.seeds[i]}.id() + "@estimated";
      const double v =
          r.contains("cross") && r["cross"].contains(id) ? get(r["cross"][id], {"eval", "unseen", "mae"}) : NAN;
      cross_u.push_back(v);
    }
    cross_ch =
        paired_percent_change(per_seed(r, plan, Variant::uniform, plan.uniform_dp, {"eval", "unseen", "mae"}), cross_u);
    md << "| real-trained, estimated test gaze | | | " << full(cross_u, 4) << " | | | " << percent(cross_ch)
       << " | |\n";
    auto zero_s = per_seed(r, plan, Variant::uniform, plan.uniform_dp, {"eval", "seen", "zero_mae"});
    auto zero_u = per_seed(r, plan, Variant::uniform, plan.uniform_dp, {"eval", "unseen", "zero_mae"});
    md << "| always 0 deg (reference) | " << pm(spread(zero_s), 4) << " | | " << pm(spread(zero_u), 4)
       << " | | | | |\n\n";
    chart.groups = {seen, unseen};
    save_png(out / "methods_mae.png", render_bar_chart(chart));
  }

  void mc_variance() {
    md << "## 3. MC uncertainty\n\n";
    md << "Mean MC variance (deg², population variance of " << plan.mc_passes
       << " passes) on the unseen tracks, the gaze "
       << "variants at dp " << shortest(plan.gaze_dp) << " and uniform at dp " << shortest(plan.matched_uniform_dp)
       << " (the paper's matched average drop rate); the drop rate column is the measured one. ![MC "
          "variance](mc_variance.png)\n\n";
    md << "| method | drop rate | unseen MC var | seen MC var | paper (unseen) |\n|---|---|---|---|---|\n";
    struct Row {
      Variant v;
      double dp;
      double paper;
    };
    const std::vector<Row> rows = {{Variant::real, plan.gaze_dp, paper::mc_var_real},
                                   {Variant::estimated, plan.gaze_dp, paper::mc_var_estimated},
                                   {Variant::blob, plan.gaze_dp, paper::mc_var_blob},
                                   {Variant::uniform, plan.matched_uniform_dp, paper::mc_var_uniform}};
    BarChart chart{"MC variance at matched drop rate (unseen tracks)", "MC variance, deg^2", {}, {}};
    BarGroup g{"unseen", style::blue, {}, {}, {}};
    std::vector<double> means;
    for (const Row& row : rows) {
      auto u = per_seed(r, plan, row.v, row.dp, {"eval", "unseen", "mc_var"});
      md << "| " << label(row.v, row.dp) << " | "
         << pm(spread(per_seed(r, plan, row.v, row.dp, {"eval", "unseen", "drop_rate"})), 3) << " | " << full(u, 6)
         << " | " << full(per_seed(r, plan, row.v, row.dp, {"eval", "seen", "mc_var"}), 6) << " | "
         << fixed(row.paper, 2) << " |\n";
      const Spread s = spread(u);
      means.push_back(s.mean);
      chart.categories.push_back(label(row.v, row.dp));
      g.mean.push_back(s.mean);
      g.err.push_back(s.sd);
      g.points.push_back(u);
    }
    chart.groups = {g};
    save_png(out / "mc_variance.png", render_bar_chart(chart));
    bool ordered = true, measured = true;
    for (std::size_t i = 0; i < means.size(); ++i) measured = measured && std::isfinite(means[i]);
    for (std::size_t i = 1; i < means.size(); ++i) ordered = ordered && means[i - 1] < means[i];
    std::string here;
    for (std::size_t i = 0; i < means.size(); ++i) here += (i ? " / " : "") + fixed(means[i], 5);
    claim("MC variance, unseen, matched drop rate: real < estimated < blob < uniform", "2.23 < 2.60 < 3.88 < 4.36 deg²",
          here + " deg²",
          !measured ? "not measured"
          : ordered ? "holds (means)"
                    : "does not hold");
    md << "\nVariance against the measured drop rate over the dp sweep: ![variance vs drop "
          "rate](variance_vs_drop.png)\n\n";
    LineChart line{"Unseen MC variance against the measured drop rate", "average drop rate", "MC variance, deg^2", {}};
    for (auto [v, colour] :
         {std::pair{Variant::uniform, style::sky_blue}, std::pair{Variant::real, style::vermillion}}) {
      ChartSeries s{vname(v), colour, {}, {}, {}};
      for (double dp : plan.dp_sweep) {
        const Spread d = spread(per_seed(r, plan, v, dp, {"eval", "unseen", "drop_rate"}));
        const Spread m = spread(per_seed(r, plan, v, dp, {"eval", "unseen", "mc_var"}));
        s.x.push_back(d.mean);
        s.y.push_back(m.mean);
        s.err.push_back(m.sd);
      }
      line.series.push_back(s);
    }
    save_png(out / "variance_vs_drop.png", render_line_chart(line));
  }

  void table1() {
    md << "## 4. Gaze maps (the paper's Table 1)\n\n";
    const json& t = r.value("table1", json::object());
    if (t.contains("skipped")) {
      md << "Skipped: " << t["skipped"].get<std::string>() << "\n\n";
      return;
    }
    const json& g = r.value("gaze_network", json::object());
    if (g.value("trained", false))
      md << "The gaze network trained here: " << g.value("epochs", 0) << " epochs ("
         << (g.value("gan", true) ? "Pix2Pix" : "L1") << ") on " << g.value("train_frames", 0L)
         << " frames of the seen tracks, best epoch " << g.value("best_epoch", 0) << ", "
         << fixed(num(g.value("seconds", json())) / 60, 1) << " min. One gaze network (seed 1) serves every seed.\n\n";
    else
      md << "The gaze network: " << g.value("model", std::string("?")) << " (given).\n\n";
    md << "KL (lower is better) and CC (higher is better) against the real gaze map at 128 x 64; the change of the "
          "estimate "
          "against the centre blob.\n\n| track | split | frames | blob KL | estimated KL | KL change | blob CC | "
          "estimated CC | CC change |\n|---|---|---|---|---|---|---|---|---|\n";
    auto row = [&](const std::string& name, const std::string& split, const json& e) {
      const double bk = num(e["blob_kl"]), ek = num(e["est_kl"]), bc = num(e["blob_cc"]), ec = num(e["est_cc"]);
      md << "| " << name << " | " << split << " | " << e.value("frames", 0L) << " | " << fixed(bk, 3) << " | "
         << fixed(ek, 3) << " | " << signed_pct(100 * (ek - bk) / bk) << " | " << fixed(bc, 3) << " | " << fixed(ec, 3)
         << " | " << signed_pct(100 * (ec - bc) / bc) << " |\n";
    };
    int beats = 0, tracks = 0, goal = 0, unseen_tracks = 0;
    const json tracks_json = t.value("tracks", json::object());  // a named copy: items() must not outlive it
    for (auto& [name, e] : tracks_json.items()) {
      row(name, e.value("split", std::string()), e);
      ++tracks;
      const double bk = num(e["blob_kl"]), ek = num(e["est_kl"]), bc = num(e["blob_cc"]), ec = num(e["est_cc"]);
      beats += ek < bk && ec > bc;
      if (e.value("split", std::string()) == "unseen") ++unseen_tracks, goal += ek <= 0.6 * bk;
    }
    row("**seen**", "", t.value("seen", json::object()));
    row("**unseen**", "", t.value("unseen", json::object()));
    md << "\n";
    auto pct = [&](const char* split, const char* a, const char* b) {
      const double x = get(t, {split, a}), y = get(t, {split, b});
      return 100 * (y - x) / x;
    };
    claim("Table 1: the estimated maps beat the centre blob on every track (KL and CC)",
          "KL " + signed_pct(paper::kl_seen) + " seen, " + signed_pct(paper::kl_unseen) + " unseen; CC " +
              signed_pct(paper::cc_seen) + " / " + signed_pct(paper::cc_unseen),
          "KL " + signed_pct(pct("seen", "blob_kl", "est_kl")) + " / " +
              signed_pct(pct("unseen", "blob_kl", "est_kl")) + "; CC " + signed_pct(pct("seen", "blob_cc", "est_cc")) +
              " / " + signed_pct(pct("unseen", "blob_cc", "est_cc")) + "; " + std::to_string(beats) + " of " +
              std::to_string(tracks) + " tracks",
          tracks == 0       ? "not measured"
          : beats == tracks ? "holds"
                            : "does not hold on every track");
    claim("(our goal) estimated KL at least 40% below the blob's on every unseen track", "",
          std::to_string(goal) + " of " + std::to_string(unseen_tracks) + " unseen tracks",
          unseen_tracks == 0      ? "not measured"
          : goal == unseen_tracks ? "met"
                                  : "not met");
  }

  // One closed-loop figure per seed for a policy and traffic ("all": pooled over the traffic settings).
  std::vector<double> loop(const std::string& policy, const std::string& traffic, const char* field) const {
    std::vector<double> out;
    const json& cl = r.value("closed_loop", json::object());
    for (auto s : plan.seeds) {
      if (traffic != "all") {
        const std::string id = policy + "|" + traffic + "|s" + std::to_string(s);
        out.push_back(cl.contains(id) ? get(cl[id], {"summary", field}) : NAN);
        continue;
      }
      double sum = 0;
      int n = 0;
      for (const auto& t : plan.closed_loop_traffic) {
        const std::string id = policy + "|" + t + "|s" + std::to_string(s);
        const double v = cl.contains(id) ? get(cl[id], {"summary", field}) : NAN;
        if (std::isfinite(v)) sum += v, ++n;
      }
      // Rates pool over the settings that have them (no traffic: no overtakes); distances need all.
      const bool rate = std::string(field) == "overtake_success";
      out.push_back(n > 0 && (rate || n == static_cast<int>(plan.closed_loop_traffic.size())) ? sum / n : NAN);
    }
    return out;
  }

  void table2() {
    md << "## 5. Closed loop on the unseen tracks (the paper's Table 2)\n\n";
    if (r.contains("closed_loop_skipped")) {
      md << "Skipped: " << r["closed_loop_skipped"].get<std::string>() << "\n\n";
      return;
    }
    md << "Each seed's models drive one " << shortest(plan.closed_loop_km) << " km episode (x"
       << plan.closed_loop_episodes
       << ") on every unseen track per traffic setting; the expert gives the overtake command; after an infraction the "
          "car "
          "is put back on its lane (docs/closed-loop.md). Distances in m; a distance between infractions with none is "
          "the "
          "distance driven (a lower bound). ![closed loop](closed_loop.png)\n\n";
    md << "| policy | traffic | distance w/o infraction | distance between infractions | overtake success | "
          "infractions/km |\n|---|---|---|---|---|---|\n";
    const std::vector<std::pair<std::string, std::string>> policies = {
        {"expert", "the expert (reference)"},
        {"zero", "always straight (reference)"},
        {"uniform", label(Variant::uniform, plan.uniform_dp)},
        {"real", label(Variant::real, plan.gaze_dp)},
        {"estimated", label(Variant::estimated, plan.gaze_dp)}};
    std::vector<std::string> traffics = plan.closed_loop_traffic;
    traffics.push_back("all");
    BarChart chart{"Closed loop, unseen tracks: distance between infractions", "m", {}, {}};
    const std::vector<cv::Scalar> colours = {style::sky_blue, style::vermillion, style::bluish_green, style::orange};
    for (std::size_t ti = 0; ti < traffics.size(); ++ti)
      chart.groups.push_back({traffics[ti], colours[ti % colours.size()], {}, {}, {}});
    for (const auto& [p, name] : policies) {
      chart.categories.push_back(p);
      for (std::size_t ti = 0; ti < traffics.size(); ++ti) {
        const std::string& t = traffics[ti];
        auto between = loop(p, t, "distance_between_m");
        md << "| " << name << " | " << t << " | " << full(loop(p, t, "distance_to_first_m"), 0) << " | "
           << full(between, 0) << " | " << full(loop(p, t, "overtake_success"), 2) << " | "
           << full(loop(p, t, "infractions_per_km"), 2) << " |\n";
        const Spread s = spread(between);
        chart.groups[ti].mean.push_back(s.mean);
        chart.groups[ti].err.push_back(s.sd);
        chart.groups[ti].points.push_back(between);
      }
    }
    save_png(out / "closed_loop.png", render_bar_chart(chart));
    md << "\nPaired changes against uniform dropout, pooled over the traffic settings (per seed, then mean ± sd):\n\n";
    md << "| policy | distance w/o infraction | distance between | overtake success (percentage points) | paper "
          "(estimated) |\n|---|---|---|---|---|\n";
    for (const char* p : {"real", "estimated"}) {
      auto d1 =
          paired_percent_change(loop("uniform", "all", "distance_to_first_m"), loop(p, "all", "distance_to_first_m"));
      auto d2 =
          paired_percent_change(loop("uniform", "all", "distance_between_m"), loop(p, "all", "distance_between_m"));
      // Success rates can be 0 for uniform dropout: compared as a difference in percentage points.
      std::vector<double> d3;
      const auto su = loop("uniform", "all", "overtake_success"), sp = loop(p, "all", "overtake_success");
      for (std::size_t i = 0; i < su.size() && i < sp.size(); ++i)
        if (std::isfinite(su[i]) && std::isfinite(sp[i])) d3.push_back(100 * (sp[i] - su[i]));
      md << "| " << p << " | " << percent(d1) << " | " << percent(d2) << " | " << percent(d3) << " | "
         << (std::string(p) == "estimated"
                 ? signed_pct(paper::distance_without_infraction) + " / " +
                       signed_pct(paper::distance_between_infractions) + " / " + signed_pct(paper::overtake_success)
                 : "")
         << " |\n";
      if (std::string(p) == "estimated") {
        claim("Table 2: estimated gaze drives farther without infraction than uniform",
              signed_pct(paper::distance_without_infraction), percent(d1), verdict(d1, false));
        claim("Table 2: ... farther between infractions", signed_pct(paper::distance_between_infractions), percent(d2),
              verdict(d2, false));
        claim("Table 2: ... overtakes more successfully", signed_pct(paper::overtake_success) + " (relative)",
              percent(d3) + " points", verdict(d3, false));
      }
    }
    md << "\n";
  }

  void warnings() {
    std::vector<std::string> near;
    std::map<std::string, std::vector<std::string>> skipped;  // reason -> runs
    const json runs = r.value("runs", json::object());
    for (auto& [id, run] : runs.items()) {
      if (run.value("near_zero", false)) near.push_back(id);
      if (run.contains("skipped")) skipped[run["skipped"].get<std::string>()].push_back(id);
    }
    md << "## 6. Warnings\n\n";
    for (const auto& [reason, ids] : skipped) {
      md << "Not trained (" << reason << "): ";
      for (std::size_t i = 0; i < ids.size(); ++i) md << (i ? ", " : "") << "`" << ids[i] << "`";
      md << ".\n\n";
    }
    if (near.empty()) {
      md << "No network ended near the always-zero baseline (validation MAE within 10% of it).\n\n";
      return;
    }
    md << near.size()
       << " model(s) ended with a seen MAE within 10% of always steering 0 (most likely a constant output: "
          "the plateau a high drop rate can hold a network on); they are in the figures above as they are: ";
    for (std::size_t i = 0; i < near.size(); ++i) md << (i ? ", " : "") << "`" << near[i] << "`";
    md << ".\n\n";
  }
};

}  // namespace

std::string verdict(const std::vector<double>& changes, bool expect_negative) {
  const Spread s = spread(changes);
  if (s.n == 0) return "not measured";
  const bool mean_ok = expect_negative ? s.mean < 0 : s.mean > 0;
  const bool all_ok = expect_negative ? s.max < 0 : s.min > 0;
  if (all_ok) return "holds on every seed";
  if (mean_ok) return "holds on average, not on every seed";
  return "does not hold";
}

fs::path write_report(const fs::path& out, const json& results, const ReportPlan& plan, const ReportContext& context) {
  Writer w{out, results, plan, {}, {}};
  w.header(context);
  std::ostringstream body;
  std::swap(w.md, body);  // the sections first, so that the summary of claims can lead
  w.dp_sweep();
  w.methods_table();
  w.mc_variance();
  w.table1();
  w.table2();
  w.warnings();
  std::string sections = w.md.str();
  std::ostringstream final_md;
  final_md << body.str();
  final_md
      << "## The paper's claims, one by one\n\n"
         "Steering here is the road-wheel angle of highway curves (under ~1 deg), so absolute MAE and variance are far "
         "smaller than the paper's; the claims are compared by direction and relative size. \"Holds on every seed\" "
         "means every same-seed paired difference has the paper's sign.\n\n"
         "| claim | paper | here | verdict |\n|---|---|---|---|\n";
  for (const auto& c : w.claims) final_md << c << "\n";
  final_md << "\n" << sections;
  const fs::path md = out / "report.md";
  atomic_write_file(md, final_md.str());
  return md;
}

}  // namespace gd::app
