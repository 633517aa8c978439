#include "core/nn/pilotnet.hpp"

#include <algorithm>
#include <cstring>
#include <nlohmann/json.hpp>

#include "core/nn/check.hpp"
#include "core/nn/init.hpp"

namespace gd::nn {

namespace {
constexpr Shape a1_shape{1, 24, 31, 98}, a2_shape{1, 36, 14, 47}, a3_shape{1, 48, 5, 22}, a4_shape{1, 64, 3, 20},
    a5_shape{1, 64, 1, 18}, flat_shape{1, 1152, 1, 1}, f1_shape{1, 100, 1, 1}, f2_shape{1, 50, 1, 1},
    f3_shape{1, 10, 1, 1}, y_shape{1, 1, 1, 1};
}  // namespace

PilotNet::PilotNet(ThreadPool& pool, std::uint64_t init_seed) : PilotNet(pool, zero_weights) {
  init_uniform_fan_in(params_, init_seed);
}

PilotNet::PilotNet(ThreadPool& pool, ZeroWeights)
    : pool_(&pool),
      conv1_(params_, "conv1", 1, 24, 5, 2),
      conv2_(params_, "conv2", 24, 36, 5, 2),
      conv3_(params_, "conv3", 36, 48, 5, 2),
      conv4_(params_, "conv4", 48, 64, 3, 1),
      conv5_(params_, "conv5", 64, 64, 3, 1),
      fc1_(params_, "fc1", 1152, 100),
      fc2_(params_, "fc2", 100, 50),
      fc3_(params_, "fc3", 50, 10),
      fc4_(params_, "fc4", 10, 1) {
  params_.allocate();
  bind_all();
  // Each conv is followed by a ReLU: the conv layers store max(0, .) themselves (one pass less per layer).
  for (Conv2D* c : {&conv1_, &conv2_, &conv3_, &conv4_, &conv5_}) c->set_fused_relu(true);
  GD_CHECK(params_.parameter_count() == parameter_count, "PilotNet parameter count");
}

void PilotNet::bind_all() {
  for (Layer* l :
       std::initializer_list<Layer*>{&conv1_, &conv2_, &conv3_, &conv4_, &conv5_, &fc1_, &fc2_, &fc3_, &fc4_})
    l->bind(params_);
}

Conv2D& PilotNet::conv(int i) {
  static constexpr Conv2D PilotNet::*convs[] = {&PilotNet::conv1_, &PilotNet::conv2_, &PilotNet::conv3_,
                                                &PilotNet::conv4_, &PilotNet::conv5_};
  GD_CHECK(i >= 0 && i < 5, "conv index 0..4");
  return this->*convs[i];
}

Dense& PilotNet::dense(int i) {
  static constexpr Dense PilotNet::*denses[] = {&PilotNet::fc1_, &PilotNet::fc2_, &PilotNet::fc3_, &PilotNet::fc4_};
  GD_CHECK(i >= 0 && i < 4, "dense index 0..3");
  return this->*denses[i];
}

nlohmann::json PilotNet::architecture() {
  using nlohmann::json;
  auto conv = [](const char* name, int in, int out, int k, int s) {
    return json{{"name", name}, {"type", "conv2d"}, {"in_channels", in}, {"out_channels", out},
                {"kernel", k},  {"stride", s},      {"padding", 0}};
  };
  auto dense = [](const char* name, int in, int out) {
    return json{{"name", name}, {"type", "dense"}, {"in_features", in}, {"out_features", out}};
  };
  auto relu = [] { return json{{"type", "relu"}}; };
  auto md = [](const char* name, int h, int w) {
    return json{{"name", name}, {"type", "modulated_dropout"}, {"keep_map", {1, h, w}}};
  };
  json layers = json::array({conv("conv1", 1, 24, 5, 2),
                             relu(),
                             md("md1", 31, 98),
                             conv("conv2", 24, 36, 5, 2),
                             relu(),
                             md("md2", 14, 47),
                             conv("conv3", 36, 48, 5, 2),
                             relu(),
                             conv("conv4", 48, 64, 3, 1),
                             relu(),
                             conv("conv5", 64, 64, 3, 1),
                             relu(),
                             json{{"type", "flatten"}},
                             dense("fc1", 1152, 100),
                             relu(),
                             dense("fc2", 100, 50),
                             relu(),
                             dense("fc3", 50, 10),
                             relu(),
                             dense("fc4", 10, 1)});
  return json{{"name", "pilotnet-gray"}, {"input", {1, 66, 200}}, {"output", "steering_deg"}, {"layers", layers}};
}

void PilotNet::ensure(int rows, bool backward) {
  for (auto [buf, s] : {std::pair{&a1_, a1_shape},
                        {&a2_, a2_shape},
                        {&a3_, a3_shape},
                        {&a4_, a4_shape},
                        {&a5_, a5_shape},
                        {&f1_, f1_shape},
                        {&f2_, f2_shape},
                        {&f3_, f3_shape},
                        {&y_, y_shape}})
    buf->ensure(s.with_n(rows).size());
  if (!backward) return;
  for (auto [buf, s] : {std::pair{&g1_, a1_shape},
                        {&g2_, a2_shape},
                        {&g3_, a3_shape},
                        {&g4_, a4_shape},
                        {&g5_, a5_shape},
                        {&gf1_, f1_shape},
                        {&gf2_, f2_shape},
                        {&gf3_, f3_shape}})
    buf->ensure(s.with_n(rows).size());
}

void PilotNet::reserve(int batch) {
  ensure(batch, true);
  if (rows1_.size() < static_cast<std::size_t>(batch)) rows1_.resize(static_cast<std::size_t>(batch));
  if (rows2_.size() < static_cast<std::size_t>(batch)) rows2_.resize(static_cast<std::size_t>(batch));
}

static void check_batch(const PilotNetBatch& b) {
  const int n = b.images.shape.n;
  GD_CHECK(b.images.shape == PilotNet::input_shape.with_n(n), "PilotNet images must be (N,1,66,200)");
  GD_CHECK(b.keep1.shape == PilotNet::keep1_shape.with_n(n), "PilotNet keep1 must be (N,1,31,98)");
  GD_CHECK(b.keep2.shape == PilotNet::keep2_shape.with_n(n), "PilotNet keep2 must be (N,1,14,47)");
}

// A modulated dropout then a convolution: out row r = conv(x[inputs[r]] * mask of rows[r]) (inputs
// empty: x[r]). fuse: the convolution applies the mask in its phase split and d is not written;
// otherwise the masked map goes to d first (the GEMM kernels).
static void dropout_then_conv(ModulatedDropout& md, Conv2D& conv, ConstTensor x, std::span<const int> inputs,
                              ConstTensor keep, std::span<const DropoutRow> rows, DropoutMode mode, std::uint64_t seed,
                              bool fuse, FloatBuffer& d, Tensor out, ThreadPool& pool) {
  if (fuse) {
    md.draw_rows(keep, rows, mode, seed, pool);
    conv.forward_masked(x, inputs, md.multiplier(), out, pool);
    return;
  }
  const Shape ds = x.shape.with_n(out.shape.n);
  Tensor masked{d.ensure(ds.size()), ds};
  md.forward_rows(x, keep, rows, masked, mode, seed, pool);
  conv.forward(masked, out, pool);
}

void PilotNet::forward_after_conv2(int rows, ConstTensor keep2, std::span<const DropoutRow> rows2, DropoutMode mode,
                                   std::uint64_t seed, bool fuse_md2) {
  ThreadPool& pool = *pool_;
  Tensor a2{a2_.data(), a2_shape.with_n(rows)}, a3{a3_.data(), a3_shape.with_n(rows)},
      a4{a4_.data(), a4_shape.with_n(rows)}, a5{a5_.data(), a5_shape.with_n(rows)},
      f1{f1_.data(), f1_shape.with_n(rows)}, f2{f2_.data(), f2_shape.with_n(rows)},
      f3{f3_.data(), f3_shape.with_n(rows)}, y{y_.data(), y_shape.with_n(rows)};
  dropout_then_conv(md2_, conv3_, a2, {}, keep2, rows2, mode, seed, fuse_md2, d2_, a3, pool);
  conv4_.forward(a3, a4, pool);
  conv5_.forward(a4, a5, pool);
  fc1_.forward(a5.reshaped(flat_shape.with_n(rows)), f1, pool);
  relu_.forward(f1, f1, pool);
  fc2_.forward(f1, f2, pool);
  relu_.forward(f2, f2, pool);
  fc3_.forward(f2, f3, pool);
  relu_.forward(f3, f3, pool);
  fc4_.forward(f3, y, pool);
}

ConstTensor PilotNet::forward(const PilotNetBatch& batch, const DropoutControl& dropout) {
  check_batch(batch);
  const int n = batch.images.shape.n;
  ensure(n, false);
  if (rows2_.size() < static_cast<std::size_t>(n)) rows2_.resize(static_cast<std::size_t>(n));
  Tensor a1{a1_.data(), a1_shape.with_n(n)};
  conv1_.forward(batch.images, a1, *pool_);  // ReLU fused
  for (int i = 0; i < n; ++i)
    rows2_[static_cast<std::size_t>(i)] = {i, i, dropout.pass,
                                           dropout.sample_ids ? dropout.sample_ids[i] : static_cast<std::uint32_t>(i)};
  const std::span<const DropoutRow> rows{rows2_.data(), static_cast<std::size_t>(n)};
  // With the direct kernels conv2 and conv3 apply the dropout masks as they split their inputs into
  // phases: the masked maps are never written, here or in backward (docs/nn-speed.md).
  fuse_md1_ = conv2_.kernels() != ConvKernels::gemm;
  fuse_md2_ = conv3_.kernels() != ConvKernels::gemm;
  dropout_then_conv(md1_, conv2_, a1, {}, batch.keep1, rows, dropout.mode, dropout.seed, fuse_md1_, d1_,
                    Tensor{a2_.data(), a2_shape.with_n(n)}, *pool_);
  forward_after_conv2(n, batch.keep2, rows, dropout.mode, dropout.seed, fuse_md2_);
  rows_ = n;
  images_ = batch.images;
  backward_ready_ = true;
  return {y_.data(), y_shape.with_n(n)};
}

void PilotNet::backward(ConstTensor dloss_dy) {
  GD_CHECK(backward_ready_, "PilotNet::backward without a batch forward");
  const int n = rows_;
  GD_CHECK(dloss_dy.shape.size() == static_cast<std::size_t>(n), "PilotNet::backward dL/dy must be (N,1,1,1)");
  ensure(n, true);
  ThreadPool& pool = *pool_;
  auto t = [n](FloatBuffer& b, Shape s) { return Tensor{b.data(), s.with_n(n)}; };
  Tensor a1 = t(a1_, a1_shape), d1 = t(d1_, a1_shape), a2 = t(a2_, a2_shape), d2 = t(d2_, a2_shape),
         a3 = t(a3_, a3_shape), a4 = t(a4_, a4_shape), a5 = t(a5_, a5_shape), f1 = t(f1_, f1_shape),
         f2 = t(f2_, f2_shape), f3 = t(f3_, f3_shape), y = t(y_, y_shape);
  Tensor g1 = t(g1_, a1_shape), g2 = t(g2_, a2_shape), g3 = t(g3_, a3_shape), g4 = t(g4_, a4_shape),
         g5 = t(g5_, a5_shape), gf1 = t(gf1_, f1_shape), gf2 = t(gf2_, f2_shape), gf3 = t(gf3_, f3_shape);
  ConstTensor dy{dloss_dy.data, y_shape.with_n(n)};
  fc4_.backward(f3, y, dy, gf3, pool);
  relu_.backward(f3, f3, gf3, gf3, pool);
  fc3_.backward(f2, f3, gf3, gf2, pool);
  relu_.backward(f2, f2, gf2, gf2, pool);
  fc2_.backward(f1, f2, gf2, gf1, pool);
  relu_.backward(f1, f1, gf1, gf1, pool);
  const Shape flat = flat_shape.with_n(n);
  fc1_.backward(a5.reshaped(flat), f1, gf1, g5.reshaped(flat), pool);
  relu_.backward(a5, a5, g5, g5, pool);
  conv5_.backward(a4, a5, g5, g4, pool);
  relu_.backward(a4, a4, g4, g4, pool);
  conv4_.backward(a3, a4, g4, g3, pool);
  relu_.backward(a3, a3, g3, g3, pool);
  if (fuse_md2_)  // g2 = dL/d(d2)
    conv3_.backward_masked(a2, md2_.multiplier(), g3, g2, pool);
  else
    conv3_.backward(d2, a3, g3, g2, pool);
  md2_.backward_through_relu(g2, a2, g2, pool);  // g2 = dL/d(conv2 output), through MD2 and ReLU
  if (fuse_md1_)                                 // g1 = dL/d(d1)
    conv2_.backward_masked(a1, md1_.multiplier(), g2, g1, pool);
  else
    conv2_.backward(d1, a2, g2, g1, pool);
  md1_.backward_through_relu(g1, a1, g1, pool);
  conv1_.backward(images_, a1, g1, Tensor{}, pool);
}

void PilotNet::mc_forward(const PilotNetBatch& batch, const McOptions& options, std::span<float> samples) {
  check_batch(batch);
  const int n = batch.images.shape.n, passes = options.passes;
  GD_CHECK(passes > 0 && options.rows_per_batch > 0, "MC needs passes > 0 and rows_per_batch > 0");
  GD_CHECK(samples.size() == static_cast<std::size_t>(n) * passes, "MC samples must hold N*T values");
  backward_ready_ = false;
  if (n == 0) return;
  // The shared prefix: conv1 + ReLU once per image.
  Tensor prefix = prefix_.tensor(a1_shape.with_n(n));
  conv1_.forward(batch.images, prefix, *pool_);  // ReLU fused
  const long total = static_cast<long>(n) * passes;
  const int chunk = static_cast<int>(std::min<long>(options.rows_per_batch, total));
  ensure(chunk, false);
  if (rows1_.size() < static_cast<std::size_t>(chunk)) rows1_.resize(static_cast<std::size_t>(chunk));
  if (rows2_.size() < static_cast<std::size_t>(chunk)) rows2_.resize(static_cast<std::size_t>(chunk));
  if (mc_inputs_.size() < static_cast<std::size_t>(chunk)) mc_inputs_.resize(static_cast<std::size_t>(chunk));
  // As in forward(): the masked maps of the passes (MD1's is 291 KB a pass) are never written.
  const bool fuse_md1 = conv2_.kernels() != ConvKernels::gemm, fuse_md2 = conv3_.kernels() != ConvKernels::gemm;
  for (long r0 = 0; r0 < total; r0 += chunk) {
    const int rows = static_cast<int>(std::min<long>(chunk, total - r0));
    for (int j = 0; j < rows; ++j) {
      const long r = r0 + j;
      const int image = static_cast<int>(r / passes);
      const auto pass = static_cast<std::uint32_t>(r % passes);
      const std::uint32_t id = options.sample_ids ? options.sample_ids[image] : static_cast<std::uint32_t>(image);
      rows1_[static_cast<std::size_t>(j)] = {image, image, pass, id};
      rows2_[static_cast<std::size_t>(j)] = {j, image, pass, id};
      mc_inputs_[static_cast<std::size_t>(j)] = image;
    }
    const std::span<const DropoutRow> rows1{rows1_.data(), static_cast<std::size_t>(rows)},
        rows2{rows2_.data(), static_cast<std::size_t>(rows)};
    dropout_then_conv(md1_, conv2_, prefix, {mc_inputs_.data(), static_cast<std::size_t>(rows)}, batch.keep1, rows1,
                      DropoutMode::mc, options.seed, fuse_md1, d1_, Tensor{a2_.data(), a2_shape.with_n(rows)}, *pool_);
    forward_after_conv2(rows, batch.keep2, rows2, DropoutMode::mc, options.seed, fuse_md2);
    std::memcpy(samples.data() + r0, y_.data(), sizeof(float) * static_cast<std::size_t>(rows));
  }
  rows_ = chunk;
}

DropRate PilotNet::drop_rate(int row) const {
  auto r1 = md1_.drop_rates(), r2 = md2_.drop_rates();
  GD_CHECK(row >= 0 && static_cast<std::size_t>(row) < r1.size() && static_cast<std::size_t>(row) < r2.size(),
           "drop_rate row");
  return {0.5f * (r1[static_cast<std::size_t>(row)].expected + r2[static_cast<std::size_t>(row)].expected),
          0.5f * (r1[static_cast<std::size_t>(row)].realised + r2[static_cast<std::size_t>(row)].realised)};
}

void pilotnet_keep_maps(const cv::Mat& gaze, float dp, float* keep1, float* keep2) {
  keep_map_from_gaze(gaze, dp, PilotNet::keep1_shape.h, PilotNet::keep1_shape.w, keep1);
  keep_map_from_gaze(gaze, dp, PilotNet::keep2_shape.h, PilotNet::keep2_shape.w, keep2);
}

void pilotnet_constant_keep_maps(float dp, float* keep1, float* keep2) {
  constant_keep_map(dp, PilotNet::keep1_shape.h, PilotNet::keep1_shape.w, keep1);
  constant_keep_map(dp, PilotNet::keep2_shape.h, PilotNet::keep2_shape.w, keep2);
}

void mc_statistics(std::span<const float> samples, int passes, std::span<float> mean, std::span<float> variance) {
  GD_CHECK(
      passes > 0 && samples.size() == mean.size() * static_cast<std::size_t>(passes) && variance.size() == mean.size(),
      "mc_statistics sizes");
  for (std::size_t i = 0; i < mean.size(); ++i) {
    const float* s = samples.data() + i * static_cast<std::size_t>(passes);
    double m = 0;
    for (int t = 0; t < passes; ++t) m += s[t];
    m /= passes;
    double v = 0;
    for (int t = 0; t < passes; ++t) v += (s[t] - m) * (s[t] - m);
    mean[i] = static_cast<float>(m);
    variance[i] = static_cast<float>(v / passes);
  }
}

}  // namespace gd::nn
