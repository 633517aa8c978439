// gazedrop's PilotNet and modulated dropout against PyTorch (tests/data/nn/golden.*, written by
// tools/torch_golden.py in float64 from the model file of tools/nn_golden_model): keep maps, masks,
// outputs in train-with-mask and deterministic modes, the MSE loss and every parameter gradient.
// Tolerances are float32 rounding of a float64 reference: 2e-6 on outputs (of magnitude <= 1), 1e-5 of
// each gradient tensor's largest value (observed: 1e-7 on outputs, 8e-7 relative on gradients).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "core/nn/driving_model.hpp"
#include "core/nn/loss.hpp"
#include "core/util/fs.hpp"
#include "tests/nn/nn_test_support.hpp"
#include "tests/support/temp_dir.hpp"
#include "tools/nn_golden.hpp"

using namespace gd::nn;
using gd::nn::test::check_tensor;
using nlohmann::json;

namespace {

class Golden : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string dir = std::string(GAZEDROP_TESTDATA) + "/nn/";
    index_ = json::parse(gd::read_file(dir + "golden.json"));
    blob_ = gd::read_file(dir + "golden.bin");
  }
  std::vector<float> array(const std::string& name, std::vector<int> shape = {}) const {
    const json& a = index_["arrays"].at(name);
    std::size_t count = 1;
    for (auto d : a["shape"]) count *= d.get<std::size_t>();
    if (!shape.empty()) {
      EXPECT_EQ(a["shape"].get<std::vector<int>>(), shape) << name;
    }
    const std::size_t offset = a["offset"].get<std::size_t>();
    EXPECT_LE(offset + 4 * count, blob_.size());
    std::vector<float> v(count);
    std::memcpy(v.data(), blob_.data() + offset, 4 * count);
    return v;
  }
  static double max_abs(const std::vector<float>& v) {
    double m = 0;
    for (float x : v) m = std::max(m, std::abs(static_cast<double>(x)));
    return m;
  }
  json index_;
  std::string blob_;
};

TEST_F(Golden, PilotNetMatchesTorch) {
  ThreadPool pool(2);
  PilotNet net = gd::golden::make_network(pool, gd::golden::follow_seed);
  PilotNet overtake = gd::golden::make_network(pool, gd::golden::overtake_seed);
  // The fixture was computed from exactly these weights (read by torch from the model file).
  ASSERT_EQ(gd::golden::parameter_crc32(net), index_["follow_params_crc32"].get<std::uint32_t>());
  ASSERT_EQ(gd::golden::parameter_crc32(overtake), index_["overtake_params_crc32"].get<std::uint32_t>());
  // And through a model file written now and read back.
  gd::test::TempDir dir;
  save_driving_model(dir / "golden.gdm", gd::golden::model_info(), net, &overtake);
  DrivingModel loaded = load_driving_model(dir / "golden.gdm", pool);
  ASSERT_EQ(gd::golden::parameter_crc32(*loaded.follow), index_["follow_params_crc32"].get<std::uint32_t>());

  const int n = 3;
  const float dp = index_["dp"].get<float>();
  auto images = array("images", {n, 1, 66, 200});
  auto gaze = array("gaze", {n, 1, 66, 200});
  auto targets = array("targets", {n});
  double worst = 0;

  // Keep maps: cv::resize(INTER_LINEAR) + min-max against torch's interpolate(bilinear, align_corners=False).
  std::vector<float> k1(static_cast<std::size_t>(n) * 31 * 98), k2(static_cast<std::size_t>(n) * 14 * 47);
  for (int i = 0; i < n; ++i) {
    cv::Mat g(66, 200, CV_32F, gaze.data() + i * 13200);
    pilotnet_keep_maps(g, dp, k1.data() + i * 31 * 98, k2.data() + i * 14 * 47);
  }
  auto tk1 = array("keep1", {n, 1, 31, 98}), tk2 = array("keep2", {n, 1, 14, 47});
  EXPECT_LT(check_tensor("keep1", k1.data(), tk1.data(), k1.size()), 1e-6);
  EXPECT_LT(check_tensor("keep2", k2.data(), tk2.data(), k2.size()), 1e-6);
  // The constant third map gives K = 1-dp everywhere, on both sides.
  for (int p = 0; p < 31 * 98; ++p) ASSERT_EQ(k1[static_cast<std::size_t>(2 * 31 * 98 + p)], 1.0f - dp);

  // Masks: our M = (K > U) for torch's U equals torch's M except at exact ties.
  auto u1 = array("uniform1"), u2 = array("uniform2"), m1 = array("mask1"), m2 = array("mask2");
  int differ = 0, ties = 0;
  for (auto [k, u, m] : {std::tuple{&k1, &u1, &m1}, {&k2, &u2, &m2}})
    for (std::size_t i = 0; i < k->size(); ++i) {
      const bool ours = (*k)[i] > (*u)[i];
      if (ours != ((*m)[i] == 1.0f)) (std::abs((*k)[i] - (*u)[i]) < 1e-6f ? ties : differ)++;
    }
  EXPECT_EQ(differ, 0);
  EXPECT_LE(ties, 2);

  PilotNetBatch batch{{images.data(), PilotNet::input_shape.with_n(n)},
                      {k1.data(), PilotNet::keep1_shape.with_n(n)},
                      {k2.data(), PilotNet::keep2_shape.with_n(n)}};
  // Deterministic mode (F * K).
  auto y_det = array("y_det", {n});
  ConstTensor y = net.predict(batch);
  EXPECT_LT(check_tensor("y_det", y.data, y_det.data(), n), 2e-6 * std::max(1.0, max_abs(y_det)));
  auto y_det_o = array("y_det_overtake", {n});
  y = overtake.predict(batch);
  EXPECT_LT(check_tensor("y_det_overtake", y.data, y_det_o.data(), n), 2e-6 * std::max(1.0, max_abs(y_det_o)));

  // Train mode with torch's masks frozen, the loss and every gradient.
  std::copy(m1.begin(), m1.end(), net.md1().frozen_mask(PilotNet::keep1_shape.with_n(n)).data);
  std::copy(m2.begin(), m2.end(), net.md2().frozen_mask(PilotNet::keep2_shape.with_n(n)).data);
  auto y_train = array("y_train", {n});
  y = net.forward(batch, {DropoutMode::frozen});
  EXPECT_LT(check_tensor("y_train", y.data, y_train.data(), n), 2e-6 * std::max(1.0, max_abs(y_train)));
  std::vector<float> dy(n);
  LossValue loss = mse_loss(y, targets.data(), {dy.data(), {n, 1, 1, 1}});
  const double torch_loss = index_["loss_mse"].get<double>();
  std::printf("loss: gazedrop %.9g torch %.9g diff %.3g\n", loss.mse, torch_loss, std::abs(loss.mse - torch_loss));
  EXPECT_NEAR(loss.mse, torch_loss, 1e-6 * std::max(1.0, torch_loss));
  net.parameters().zero_grad();
  net.backward({dy.data(), {n, 1, 1, 1}});
  const ParameterArena& a = net.parameters();
  for (std::size_t e = 0; e < a.entries().size(); ++e) {
    const ParamInfo& p = a.entries()[e];
    auto want = array("grad/" + p.name, p.dims);
    const double scale = max_abs(want);
    ASSERT_GT(scale, 0) << p.name;
    const double diff = check_tensor("grad/" + p.name, a.grad({static_cast<int>(e)}), want.data(), p.count);
    worst = std::max(worst, diff / scale);
    EXPECT_LT(diff, 1e-5 * scale) << p.name;
  }
  std::printf("golden: worst max abs difference relative to the tensor's largest value: %.3g\n", worst);
}

}  // namespace
