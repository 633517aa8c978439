// The metrics against values computed independently by tools/saliency_reference.py (numpy, from the
// MIT benchmark's definitions), committed in tests/data/gaze/saliency_reference.json. CI needs no Python.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/gaze/saliency_metrics.hpp"

using namespace gd;
using nlohmann::json;

namespace {

json load_fixture() {
  std::ifstream f(std::string(GAZEDROP_TESTDATA) + "/gaze/saliency_reference.json");
  EXPECT_TRUE(f.good()) << "missing tests/data/gaze/saliency_reference.json (tools/saliency_reference.py writes it)";
  return json::parse(f);
}

cv::Mat to_mat(const json& rows) {
  cv::Mat m(static_cast<int>(rows.size()), static_cast<int>(rows[0].size()), CV_64F);
  for (int r = 0; r < m.rows; ++r)
    for (int c = 0; c < m.cols; ++c)
      m.at<double>(r, c) = rows[static_cast<std::size_t>(r)][static_cast<std::size_t>(c)].get<double>();
  return m;
}

std::vector<std::string> issues(const MetricResult& r) {
  std::vector<std::string> out;
  for (const auto& w : r.warnings) out.push_back(to_string(w.issue));
  return out;
}

void check(const std::string& name, const char* metric, const MetricResult& got, const json& want,
           const json& warnings) {
  SCOPED_TRACE(name + " " + metric);
  if (want.is_null()) {
    EXPECT_FALSE(got.value) << "expected n/a, got " << *got.value;
  } else {
    ASSERT_TRUE(got.value) << "expected " << want.get<double>() << ", got n/a";
    const double w = want.get<double>();
    EXPECT_NEAR(*got.value, w, 1e-12 * std::max(1.0, std::abs(w)));
  }
  EXPECT_EQ(issues(got), warnings.get<std::vector<std::string>>());
}

TEST(SaliencyReference, MatchesTheIndependentImplementation) {
  json doc = load_fixture();
  ASSERT_EQ(doc["format"], "gazedrop-saliency-reference/1");
  EXPECT_EQ(doc["eps"].get<double>(), saliency_eps);
  ASSERT_GE(doc["cases"].size(), 10u);
  for (const json& c : doc["cases"]) {
    const std::string name = c["name"];
    cv::Mat real = to_mat(c["real"]), est = to_mat(c["estimated"]);
    std::optional<FixationMap> fix;
    if (!c["points"].is_null()) {
      std::vector<NormalisedPoint> pts;
      for (const json& p : c["points"]) pts.push_back({p[0].get<double>(), p[1].get<double>()});
      fix = fixation_map(pts, real.cols, real.rows);
      EXPECT_EQ(static_cast<long>(fix->pixels.size()), c["fixated_pixels"].get<long>()) << name;
    }
    SaliencyScores s = saliency_scores(real, est, fix ? &*fix : nullptr);
    const json& e = c["expected"];
    const json& w = c["warnings"];
    check(name, "kl", s.kl, e["kl"], w["kl"]);
    check(name, "cc", s.cc, e["cc"], w["cc"]);
    check(name, "sim", s.sim, e["sim"], w["sim"]);
    check(name, "nss", s.nss, e["nss"], w["nss"]);
    check(name, "auc_judd", s.auc_judd, e["auc_judd"], w["auc_judd"]);
    // The float path (maps as CV_32F, as the app holds them) agrees to float precision.
    cv::Mat real32, est32;
    real.convertTo(real32, CV_32F);
    est.convertTo(est32, CV_32F);
    EXPECT_NEAR(*correlation_coefficient(real32, est32).value, e["cc"].get<double>(), 1e-5) << name;
    EXPECT_NEAR(*similarity(real32, est32).value, e["sim"].get<double>(), 1e-5) << name;
  }
}

}  // namespace
