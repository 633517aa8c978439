// The gaze model file (kind "gaze", docs/model-format.md): a round trip keeps the configuration, the header
// fields and every tensor (the loaded network computes the same maps bit for bit), the identity follows
// the bytes, and bad files are refused with a message naming the file and the check. The estimator runs a
// model on frames of any size and colour.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "core/nn/driving_model.hpp"
#include "core/nn/gaze_model.hpp"
#include "core/util/fs.hpp"
#include "tests/nn/nn_test_support.hpp"
#include "tests/support/temp_dir.hpp"

using namespace gd::nn;
using gd::InputError;
using nlohmann::json;

namespace {

// The tiny test network as a gaze model file keeps it.
GazeNetConfig tiny_stored() {
  GazeNetConfig c = test::tiny_gaze_config();
  c.disc_widths = GazeNetConfig{}.disc_widths;  // the file keeps the generator only
  return c;
}

GazeModelInfo sample_gaze_info() {
  GazeModelInfo info;
  info.config = tiny_stored();
  info.input = gaze_input_spec(info.config);
  info.data_hash = "0123456789abcdef";
  info.label_hash = "fedcba9876543210";
  info.training = {{"epochs", 3}, {"gan", true}};
  info.metrics = {{"val_kl", 1.25}, {"val_cc", 0.5}};
  info.extra = {{"note", "test"}};
  return info;
}

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.problems().str();
  }
  return "(no error)";
}

struct GazeModelFile : ::testing::Test {
  gd::test::TempDir tmp;
  ThreadPool pool{2};
  std::filesystem::path path = tmp / "gaze.gdm";
  GazeModelInfo info = sample_gaze_info();
  GazeGenerator generator{pool, tiny_stored(), 42};
  void SetUp() override { save_gaze_model(path, info, generator); }

  // The file with its header edited (and the generator's tensors, optionally edited too).
  std::string refusal(const std::function<void(json&)>& edit_header,
                      const std::function<void(std::vector<TensorRef>&)>& edit_tensors = nullptr) {
    json h = gaze_model_header(info);
    edit_header(h);
    std::vector<TensorRef> t;
    const ParameterArena& a = generator.parameters();
    for (std::size_t i = 0; i < a.entries().size(); ++i)
      t.push_back({"generator/" + a.entries()[i].name,
                   std::vector<std::int64_t>(a.entries()[i].dims.begin(), a.entries()[i].dims.end()),
                   a.value({static_cast<int>(i)})});
    if (edit_tensors) edit_tensors(t);
    const auto bad = tmp / "bad.gdm";
    write_model_file(bad, h, t);
    return message_of([&] { load_gaze_model(bad, pool); });
  }
};

TEST_F(GazeModelFile, RoundTripKeepsEverythingAndComputesTheSameMaps) {
  GazeModel m = load_gaze_model(path, pool);
  EXPECT_EQ(m.info.config, tiny_stored());
  EXPECT_EQ(m.info.input, gaze_input_spec(tiny_stored()));
  EXPECT_EQ(m.info.data_hash, info.data_hash);
  EXPECT_EQ(m.info.label_hash, info.label_hash);
  EXPECT_EQ(m.info.training, info.training);
  EXPECT_EQ(m.info.metrics, info.metrics);
  EXPECT_EQ(m.info.extra, info.extra);
  const std::string bytes = gd::read_file(path);
  EXPECT_EQ(m.identity, file_identity(bytes));
  EXPECT_EQ(m.identity, gaze_model_identity(path));
  EXPECT_EQ(m.identity.size(), 16 + 1 + std::to_string(bytes.size()).size());
  // The header says what the file is, as documented.
  const ModelFile f = ModelFile::read(path);
  EXPECT_EQ(f.header()["kind"], "gaze");
  EXPECT_EQ(f.header()["architecture"]["name"], "unet-gaze");
  EXPECT_EQ(f.header()["output"]["activation"], "sigmoid");
  EXPECT_EQ(f.header()["input"]["normalisation"]["rule"], "scale_shift");
  EXPECT_EQ(f.tensors().size(), generator.parameters().entries().size());
  auto x = gd::nn::test::random_vector(3 * 32 * 64, 5);
  ConstTensor want = generator.predict({x.data(), generator.input_shape(3)});
  std::vector<float> w(want.data, want.data + want.size());
  ConstTensor got = m.generator->predict({x.data(), m.generator->input_shape(3)});
  EXPECT_TRUE(std::equal(w.begin(), w.end(), got.data));
  // Another model (other weights) has another identity.
  GazeGenerator other(pool, tiny_stored(), 43);
  save_gaze_model(tmp / "other.gdm", info, other);
  EXPECT_NE(gaze_model_identity(tmp / "other.gdm"), m.identity);
}

TEST_F(GazeModelFile, DefaultConfigStaysUnderTwoMegabytes) {
  GazeModelInfo big;
  big.input = gaze_input_spec(big.config);
  GazeGenerator g(pool);
  save_gaze_model(tmp / "big.gdm", big, g);
  EXPECT_LT(std::filesystem::file_size(tmp / "big.gdm"), 2'000'000u);
  EXPECT_EQ(load_gaze_model(tmp / "big.gdm", pool).info.config, GazeNetConfig{});
}

TEST_F(GazeModelFile, DrivingAndGazeModelsRefuseEachOther) {
  DrivingModelInfo d;
  PilotNet net(pool);
  save_driving_model(tmp / "driving.gdm", d, net, nullptr);
  EXPECT_NE(message_of([&] {
              load_gaze_model(tmp / "driving.gdm", pool);
            }).find("driving.gdm: kind: expected \"gaze\" (a gaze network), found \"driving\""),
            std::string::npos);
  EXPECT_NE(message_of([&] { load_driving_model(path, pool); }).find("kind: expected \"driving\""), std::string::npos);
}

TEST_F(GazeModelFile, ContainerDamageIsRefusedByTheContainerChecks) {
  std::string bytes = gd::read_file(path);
  gd::atomic_write_file(tmp / "cut.gdm", bytes.substr(0, bytes.size() - 100));
  EXPECT_NE(message_of([&] { load_gaze_model(tmp / "cut.gdm", pool); }).find("cut.gdm: size: expected"),
            std::string::npos);
  bytes[bytes.size() / 2] ^= 0x01;
  gd::atomic_write_file(tmp / "flip.gdm", bytes);
  EXPECT_NE(message_of([&] { load_gaze_model(tmp / "flip.gdm", pool); }).find("flip.gdm: crc32:"), std::string::npos);
  EXPECT_NE(message_of([&] { load_gaze_model(tmp / "missing.gdm", pool); }).find("missing.gdm"), std::string::npos);
}

TEST_F(GazeModelFile, HeaderAndTensorMismatchesAreRefusedNamingTheField) {
  EXPECT_NE(refusal([](json& h) {
              h["architecture"]["widths"] = {3, 4, 5};
            }).find("architecture.widths: expected an array of 5 integers, found [3,4,5]"),
            std::string::npos);
  EXPECT_NE(refusal([](json& h) {
              h["architecture"]["input"] = {1, 50, 64};
            }).find("architecture.height: expected a multiple of 32 in 32..1024, found 50"),
            std::string::npos);
  EXPECT_NE(
      refusal([](json& h) { h["architecture"]["layers"][0]["kernel"] = 3; }).find("architecture.layers[0]: expected"),
      std::string::npos);
  EXPECT_NE(refusal([](json& h) {
              h["architecture"]["name"] = "pilotnet-gray";
            }).find("architecture.name: expected \"unet-gaze\""),
            std::string::npos);
  EXPECT_NE(refusal([](json& h) { h["input"]["crop"]["top"] = 0.25; }).find("input.crop: expected the whole frame"),
            std::string::npos);
  EXPECT_NE(refusal([](json& h) { h["input"]["width"] = 200; }).find("input: expected width 64, height 32"),
            std::string::npos);
  EXPECT_NE(refusal([](json& h) {
              h["input"]["resize"] = "INTER_LINEAR";
            }).find("input.resize: expected \"INTER_AREA\", found \"INTER_LINEAR\""),
            std::string::npos);
  EXPECT_NE(refusal([](json& h) {
              h["output"]["activation"] = "tanh";
            }).find("output.activation: expected \"sigmoid\", found \"tanh\""),
            std::string::npos);
  EXPECT_NE(refusal([](json& h) { h.erase("output"); }).find("output: expected an object, found nothing"),
            std::string::npos);
  // Several header problems are reported together.
  const std::string both = refusal([](json& h) {
    h["output"]["activation"] = "tanh";
    h["input"]["resize"] = "INTER_CUBIC";
  });
  EXPECT_NE(both.find("output.activation"), std::string::npos) << both;
  EXPECT_NE(both.find("input.resize: expected \"INTER_AREA\""), std::string::npos) << both;
  // Tensors: missing, wrong shape, extra.
  EXPECT_NE(refusal([](json&) {}, [](std::vector<TensorRef>& t) { t.pop_back(); })
                .find("tensor 'generator/dec1.bias': expected a tensor of shape [1], found nothing"),
            std::string::npos);
  EXPECT_NE(refusal([](json&) {},
                    [](std::vector<TensorRef>& t) {
                      t[0].shape = {3, 1, 2, 8};
                    })
                .find("tensor 'generator/enc1.weight': shape: expected [3,1,4,4], found [3,1,2,8]"),
            std::string::npos);
  static const float extra[1] = {0};
  EXPECT_NE(refusal([](json&) {},
                    [](std::vector<TensorRef>& t) {
                      t.push_back({"discriminator/conv1.bias", {1}, extra});
                    })
                .find("tensor 'discriminator/conv1.bias': expected only the generator's tensors"),
            std::string::npos);
}

TEST_F(GazeModelFile, EstimatorRunsOnGrayAndColourFramesOfAnySize) {
  GazeEstimator est(path, 2, 2);
  EXPECT_EQ(est.identity(), gaze_model_identity(path));
  cv::Mat gray(160, 320, CV_8UC1), colour;
  cv::randu(gray, 0, 255);
  cv::cvtColor(gray, colour, cv::COLOR_GRAY2BGR);
  cv::Mat small;
  cv::resize(gray, small, cv::Size(64, 32), 0, 0, cv::INTER_AREA);
  std::vector<cv::Mat> frames = {gray, colour, small}, maps;
  est.estimate(frames, maps);
  ASSERT_EQ(maps.size(), 3u);
  for (const auto& m : maps) {
    EXPECT_EQ(m.type(), CV_32F);
    EXPECT_EQ(m.size(), cv::Size(64, 32));
  }
  // A colour frame is its gray version; a batch gives what single frames give.
  EXPECT_EQ(cv::norm(maps[0], maps[1], cv::NORM_INF), 0.0);
  EXPECT_LT(cv::norm(est.estimate(gray), maps[0], cv::NORM_INF), 1e-6);
  // The estimator's input is the whole frame at the network's size, scaled to [-1, 1].
  std::vector<float> in(32 * 64);
  est.prepare(small, in.data());
  EXPECT_NEAR(in[0], small.at<std::uint8_t>(0, 0) * 2.0 / 255.0 - 1.0, 1e-6);
  EXPECT_NEAR(in[32 * 64 - 1], small.at<std::uint8_t>(31, 63) * 2.0 / 255.0 - 1.0, 1e-6);
}

}  // namespace
