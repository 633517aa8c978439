// Writes the binary seed inputs that cannot be cut from sample_data (docs/testing.md): small model
// files (a driving header over a few small tensors, a tiny gaze network, the sample driving model's
// header), an estimated-gaze cache and a prediction cache of the harnesses' fixed drive, each without
// its CRC32 trailer as the harnesses take it; and small recorded gaze maps (8/16-bit, gray/colour). Usage:
// make_fuzz_seeds CORPUS_DIR [SAMPLE_MODEL]
#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "core/drive/video_index.hpp"
#include "core/gaze/gaze_cache.hpp"
#include "core/infer/result_cache.hpp"
#include "core/nn/driving_model.hpp"
#include "core/nn/gaze_model.hpp"
#include "core/nn/model_file.hpp"
#include "tests/fuzz/fuzz_support.hpp"
#include "tests/nn/nn_test_support.hpp"

namespace fs = std::filesystem;
using namespace gd;
using namespace gd::fuzz;

namespace {
void put(const fs::path& dir, const std::string& name, const std::string& file_bytes) {
  fs::create_directories(dir);
  write_bytes(dir / name, std::string_view(file_bytes).substr(0, file_bytes.size() - 4));  // without the CRC32
  std::printf("%s/%s\n", dir.c_str(), name.c_str());
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: make_fuzz_seeds CORPUS_DIR [SAMPLE_DRIVING_MODEL]\n");
    return 2;
  }
  const fs::path corpus = argv[1];
  nn::ThreadPool pool(1);

  // Driving: the default header over small tensors (reaches every header and tensor-table check).
  std::vector<float> values(512, 0.25f);
  std::vector<nn::TensorRef> small = {{"follow/fc4.weight", {1, 10}, values.data()},
                                      {"follow/fc4.bias", {1}, values.data()},
                                      {"follow/fc3.weight", {10, 50}, values.data()},
                                      {"overtake/fc4.bias", {1}, values.data()}};
  put(corpus / "driving_model", "small-tensors",
      nn::encode_model_file(nn::driving_model_header(nn::DrivingModelInfo{}), small));
  if (argc > 2) {  // the sample model's real header, over one tensor
    const auto sample = nn::ModelFile::read(argv[2]);
    put(corpus / "driving_model", "sample-header", nn::encode_model_file(sample.header(), std::span(small).first(1)));
  }

  // Gaze: a whole tiny network (the smallest legal size).
  nn::GazeModelInfo info;
  info.config = nn::test::tiny_gaze_config();
  info.config.disc_widths = nn::GazeNetConfig{}.disc_widths;
  info.input = nn::gaze_input_spec(info.config);
  nn::GazeGenerator generator(pool, info.config, 7);
  const fs::path gaze_file = scratch() / "tiny-gaze.gdm";
  nn::save_gaze_model(gaze_file, info, generator);
  put(corpus / "gaze_model", "tiny-gaze", read_file(gaze_file));

  // The caches of the harnesses' fixed drive.
  const fs::path drive_dir = write_fixed_drive("drive");
  Problems problems;
  const Drive drive = Drive::open(drive_dir, problems);
  EstimatedGazeMaps maps(kGazeCacheModel, "gaze.gdm", drive, 4, 2);
  maps.set(0, cv::Mat(2, 4, CV_32F, cv::Scalar(0.5)));
  maps.set(2, cv::Mat(2, 4, CV_32F, cv::Scalar(0.125)));
  write_estimated_gaze_cache(drive, maps);
  put(corpus / "gaze_cache", "two-of-three-frames", read_file(estimated_gaze_cache_path(drive_dir, kGazeCacheModel)));

  std::vector<FramePrediction> results(kFixedFrames);
  results[0] = {1.5f, 0, 1.25f, 0.5f, 10, 0.3f, false};
  results[2] = {-2.0f, 1, -1.75f, 0.25f, 10, 0.35f, true};
  // A video index of 5 frames (the last untimed, as a B-frame decoder's end gives), two key frames.
  VideoIndex vix;
  vix.width = 64;
  vix.height = 32;
  vix.container_fps = 25;
  vix.pts_ms = {0, 40, 80, 120, 160};
  vix.keys = {0, 3};
  vix.timed_frames = 4;
  const std::string vbytes = video_index_bytes(vix, kVideoStamp);
  fs::create_directories(corpus / "video_index");
  write_bytes(corpus / "video_index" / "five-frames", std::string_view(vbytes).substr(0, vbytes.size() - 8));
  std::printf("%s/video_index/five-frames\n", corpus.c_str());
  save_prediction_cache(drive_dir, kPredictionKey, results);
  put(corpus / "prediction_cache", "two-of-three-frames",
      read_file(drive_dir / ".gazedrop" / (std::string("predictions-") + kPredictionKey + ".bin")));

  fs::create_directories(corpus / "gaze_maps");
  cv::Mat gray(4, 8, CV_8U), deep(4, 8, CV_16U), colour(4, 8, CV_8UC3, cv::Scalar(10, 200, 30));
  for (int i = 0; i < 32; ++i) {
    gray.at<std::uint8_t>(i / 8, i % 8) = static_cast<std::uint8_t>(i * 8);
    deep.at<std::uint16_t>(i / 8, i % 8) = static_cast<std::uint16_t>(i * 2000);
  }
  cv::imwrite((corpus / "gaze_maps" / "gray8.png").string(), gray);
  cv::imwrite((corpus / "gaze_maps" / "gray16.png").string(), deep);
  cv::imwrite((corpus / "gaze_maps" / "colour.png").string(), colour);
  cv::imwrite((corpus / "gaze_maps" / "gray.jpg").string(), gray);
  return 0;
}
