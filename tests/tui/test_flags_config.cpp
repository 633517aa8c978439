// Flag rules, :worst, Tab completion and the config file, without a terminal.
#include <gtest/gtest.h>

#include "app/tui/config.hpp"
#include "app/tui/flags.hpp"
#include "tests/support/temp_dir.hpp"

using namespace gd;
using namespace gd::app;

namespace {

ui::DriveState drive_with_values() {
  ui::DriveState d;
  d.frames = 10;
  d.steering.assign(10, 0.f);
  d.results.resize(10);
  for (int i = 0; i < 10; ++i) {
    d.results[static_cast<std::size_t>(i)].mc_var = static_cast<float>(i);  // 0..9
    d.results[static_cast<std::size_t>(i)].predicted = i == 3 ? 2.0f : 0.1f;
  }
  d.results[7].mc_var = NAN;  // not computed yet
  return d;
}

TEST(FlagRules, ParseAndDescribe) {
  auto r = parse_flag_rules("var>4,err>0.5,kl>p90");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->size(), 3u);
  EXPECT_EQ((*r)[0].metric, FlagMetric::var);
  EXPECT_EQ((*r)[2].metric, FlagMetric::kl);
  EXPECT_TRUE((*r)[2].percentile);
  EXPECT_EQ(describe(*r), "var>4,err>0.5,kl>p90");
  std::string why;
  EXPECT_FALSE(parse_flag_rules("speed>3", &why));
  EXPECT_NE(why.find("expected var, err, kl or diff"), std::string::npos);
  EXPECT_FALSE(parse_flag_rules("var>p120", &why));
  EXPECT_FALSE(parse_flag_rules("var>", &why));
}

TEST(FlagRules, NextFlaggedWrapsAndSkipsUnknown) {
  ui::DriveState d = drive_with_values();
  auto rules = *parse_flag_rules("var>6.5");
  EXPECT_EQ(next_flagged(d, 0, +1, rules), 8);  // 7 is unknown
  EXPECT_EQ(next_flagged(d, 8, +1, rules), 9);
  EXPECT_EQ(next_flagged(d, 9, +1, rules), 8);  // wraps
  EXPECT_EQ(next_flagged(d, 8, -1, rules), 9);
  auto err = *parse_flag_rules("err>1");
  EXPECT_EQ(next_flagged(d, 0, +1, err), 3);
  EXPECT_FALSE(next_flagged(d, 0, +1, *parse_flag_rules("var>100")));
}

TEST(FlagRules, PercentileOfTheKnownValues) {
  ui::DriveState d = drive_with_values();  // known variances 0..6, 8, 9
  auto r = resolve(*parse_flag_rules("var>p80"), d);
  EXPECT_FLOAT_EQ(static_cast<float>(r[0].threshold), 8.f);  // 9 values: index floor(0.8*9) = 7 of the sorted ones
  EXPECT_EQ(next_flagged(d, 0, +1, *parse_flag_rules("var>p80")), 9);
}

TEST(FlagRules, WorstFramesByVariance) {
  ui::DriveState d = drive_with_values();
  EXPECT_EQ(worst_frames(d, 3), (std::vector<long>{9, 8, 6}));
  EXPECT_EQ(worst_frames(d, 100).size(), 9u);
}

TEST(TuiConfig, KeysFlagAndProblemsWithLines) {
  test::TempDir tmp;
  test::write_text(tmp / "config.json",
                   "{\n  \"keys\": {\"delete_segment\": [\"d\"], \"undo\": [\"d\", \"U\"],\n"
                   "           \"fly\": [\"y\"]},\n  \"flag\": \"err>0.2\",\n  \"mc_passes\": 20,\n"
                   "  \"colors\": \"no\"\n}\n");
  TuiConfig c = load_tui_config(tmp / "config.json");
  EXPECT_EQ(c.keymap.lookup('U'), ui::Action::undo);
  EXPECT_EQ(c.keymap.lookup('u'), std::nullopt);  // undo's default key is replaced
  EXPECT_EQ(c.keymap.lookup('x'), std::nullopt);  // so is delete_segment's
  EXPECT_EQ(c.flag_rule, "err>0.2");
  EXPECT_EQ(c.mc_passes, 20);
  EXPECT_TRUE(c.colors);  // "no" is not a boolean: the default stays
  std::string all;
  for (const auto& p : c.problems) all += p + "\n";
  EXPECT_NE(all.find("config.json:3: keys.fly: expected an action name"), std::string::npos) << all;
  EXPECT_NE(all.find("key d is given to both"), std::string::npos) << all;
  EXPECT_NE(all.find("colors: expected true or false"), std::string::npos) << all;
}

TEST(TuiConfig, RetrainLauncherIsSplitIntoWords) {
  test::TempDir tmp;
  test::write_text(tmp / "config.json", "{\"retrain_mpi\": \"  mpirun -np 4   --hostfile hosts \"}\n");
  TuiConfig c = load_tui_config(tmp / "config.json");
  EXPECT_TRUE(c.problems.empty());
  EXPECT_EQ(c.retrain_mpi, (std::vector<std::string>{"mpirun", "-np", "4", "--hostfile", "hosts"}));
  test::write_text(tmp / "config.json", "{\"retrain_mpi\": 4}\n");
  TuiConfig bad = load_tui_config(tmp / "config.json");
  ASSERT_EQ(bad.problems.size(), 1u);
  EXPECT_NE(bad.problems[0].find("retrain_mpi"), std::string::npos) << bad.problems[0];
  EXPECT_TRUE(bad.retrain_mpi.empty());
}

TEST(TuiConfig, MissingFileGivesDefaults) {
  TuiConfig c = load_tui_config("/nonexistent/gazedrop/config.json");
  EXPECT_TRUE(c.problems.empty());
  EXPECT_TRUE(c.retrain_mpi.empty());
  EXPECT_EQ(c.keymap.lookup('x'), ui::Action::delete_segment);
  EXPECT_EQ(c.flag_rule, "var>p95");
}

}  // namespace
