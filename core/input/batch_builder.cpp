#include "core/input/batch_builder.hpp"

#include <numeric>

#include "core/nn/check.hpp"

namespace gd {

BatchBuilder::BatchBuilder(const PreparedFrames& frames, float dp, int max_batch)
    : frames_(frames), dp_(dp), max_batch_(max_batch) {
  images_.ensure(nn::PilotNet::input_shape.with_n(max_batch).size());
  keep1_.ensure(nn::PilotNet::keep1_shape.with_n(max_batch).size());
  keep2_.ensure(nn::PilotNet::keep2_shape.with_n(max_batch).size());
  targets_.resize(static_cast<std::size_t>(max_batch));
  ids_.resize(static_cast<std::size_t>(max_batch));
  set_pool(nullptr);
}

void BatchBuilder::set_pool(nn::ThreadPool* pool) {
  pool_ = pool;
  const std::size_t threads = static_cast<std::size_t>(pool ? pool->size() : 1);
  scratch_.assign(threads, std::vector<float>(frames_.image_bytes()));
  gaze_.resize(threads);
  for (auto& g : gaze_) g.create(frames_.spec().map_height, frames_.spec().map_width, CV_32F);
}

void BatchBuilder::fill(int b, std::size_t i, const AugmentRanges* augment, std::uint64_t seed, std::uint64_t epoch,
                        int thread) {
  const std::size_t in = nn::PilotNet::input_shape.sample_size(), k1 = nn::PilotNet::keep1_shape.sample_size(),
                    k2 = nn::PilotNet::keep2_shape.sample_size();
  float* img = images_.data() + static_cast<std::size_t>(b) * in;
  if (augment)
    augment_into(frames_.image(i), in, draw_augment(*augment, seed, epoch, frames_.refs()[i].key), frames_.spec(),
                 scratch_[static_cast<std::size_t>(thread)].data(), img);
  else
    nn::normalise_pixels(frames_.image(i), in, frames_.spec(), img);
  float* keep1 = keep1_.data() + static_cast<std::size_t>(b) * k1;
  float* keep2 = keep2_.data() + static_cast<std::size_t>(b) * k2;
  if (const std::uint8_t* g = frames_.gaze(i)) {
    cv::Mat& gaze = gaze_[static_cast<std::size_t>(thread)];
    cv::Mat(frames_.spec().map_height, frames_.spec().map_width, CV_8U, const_cast<std::uint8_t*>(g))
        .convertTo(gaze, CV_32F);
    nn::pilotnet_keep_maps(gaze, dp_, keep1, keep2);
  } else {
    nn::pilotnet_constant_keep_maps(dp_, keep1, keep2);
  }
  targets_[static_cast<std::size_t>(b)] = frames_.refs()[i].steering;
  ids_[static_cast<std::size_t>(b)] = frames_.refs()[i].key;
}

nn::PilotNetBatch BatchBuilder::build(std::span<const std::size_t> indices, const AugmentRanges* augment,
                                      std::uint64_t seed, std::uint64_t epoch) {
  const int n = static_cast<int>(indices.size());
  GD_CHECK(n > 0 && n <= max_batch_, "batch size out of range");
  if (pool_ && pool_->size() > 1 && n > 1)
    pool_->run(n,
               [&](int b, int thread) { fill(b, indices[static_cast<std::size_t>(b)], augment, seed, epoch, thread); });
  else
    for (int b = 0; b < n; ++b) fill(b, indices[static_cast<std::size_t>(b)], augment, seed, epoch, 0);
  return {{images_.data(), nn::PilotNet::input_shape.with_n(n)},
          {keep1_.data(), nn::PilotNet::keep1_shape.with_n(n)},
          {keep2_.data(), nn::PilotNet::keep2_shape.with_n(n)}};
}

float BatchBuilder::expected_drop_rate(int i) const {
  const std::size_t k1 = nn::PilotNet::keep1_shape.sample_size(), k2 = nn::PilotNet::keep2_shape.sample_size();
  const float* a = keep1_.data() + static_cast<std::size_t>(i) * k1;
  const float* b = keep2_.data() + static_cast<std::size_t>(i) * k2;
  double m1 = std::accumulate(a, a + k1, 0.0) / static_cast<double>(k1),
         m2 = std::accumulate(b, b + k2, 0.0) / static_cast<double>(k2);
  return static_cast<float>(1.0 - 0.5 * (m1 + m2));
}

}  // namespace gd
