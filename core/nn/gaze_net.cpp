#include "core/nn/gaze_net.hpp"

#include <nlohmann/json.hpp>

#include "core/nn/check.hpp"
#include "core/nn/init.hpp"

namespace gd::nn {

using nlohmann::json;

std::string check_gaze_net_config(const GazeNetConfig& c) {
  auto size_ok = [](int v) { return v >= 32 && v <= 1024 && v % 32 == 0; };
  if (!size_ok(c.height)) return "height: expected a multiple of 32 in 32..1024, found " + std::to_string(c.height);
  if (!size_ok(c.width)) return "width: expected a multiple of 32 in 32..1024, found " + std::to_string(c.width);
  for (int w : c.widths)
    if (w < 1 || w > 512) return "widths: expected channel counts in 1..512, found " + std::to_string(w);
  for (int w : c.disc_widths)
    if (w < 1 || w > 512) return "disc_widths: expected channel counts in 1..512, found " + std::to_string(w);
  return "";
}

// ---------------------------------------------------------------------------------------------------
// Generator

namespace {
int dec_in_channels(const GazeNetConfig& c, int i) {
  return i == 4 ? c.widths[4] : 2 * c.widths[static_cast<std::size_t>(i)];
}
int dec_out_channels(const GazeNetConfig& c, int i) { return i == 0 ? 1 : c.widths[static_cast<std::size_t>(i - 1)]; }
}  // namespace

GazeGenerator::GazeGenerator(ThreadPool& pool, GazeNetConfig config, std::uint64_t init_seed)
    : GazeGenerator(pool, config, zero_weights) {
  init_uniform_fan_in(params_, init_seed);
  for (auto* v : {&enc_norm_, &dec_norm_})
    for (auto& l : *v)
      if (l) l->reset_parameters();
}

GazeGenerator::GazeGenerator(ThreadPool& pool, GazeNetConfig config, ZeroWeights)
    : pool_(&pool), config_(config), drop5_(dropout_p, dropout_stream + 5), drop4_(dropout_p, dropout_stream + 4) {
  const std::string problem = check_gaze_net_config(config);
  GD_CHECK(problem.empty(), "gaze network config (check_gaze_net_config first)");
  const auto& w = config_.widths;
  enc_.resize(levels);
  enc_norm_.resize(levels);
  dec_.resize(levels);
  dec_norm_.resize(levels);
  for (int i = 0; i < levels; ++i) {
    const std::string name = "enc" + std::to_string(i + 1);
    enc_[static_cast<std::size_t>(i)] = std::make_unique<Conv2D>(
        params_, name, i == 0 ? 1 : w[static_cast<std::size_t>(i - 1)], w[static_cast<std::size_t>(i)], 4, 2);
    if (i >= 1 && i <= 3)
      enc_norm_[static_cast<std::size_t>(i)] =
          std::make_unique<InstanceNorm2D>(params_, name + "_norm", w[static_cast<std::size_t>(i)]);
  }
  for (int i = levels - 1; i >= 0; --i) {
    const std::string name = "dec" + std::to_string(i + 1);
    dec_[static_cast<std::size_t>(i)] = std::make_unique<ConvTranspose2D>(params_, name, dec_in_channels(config_, i),
                                                                          dec_out_channels(config_, i), 4, 2, 1);
    if (i >= 1)
      dec_norm_[static_cast<std::size_t>(i)] =
          std::make_unique<InstanceNorm2D>(params_, name + "_norm", dec_out_channels(config_, i));
  }
  params_.allocate();
  for (auto& l : enc_) l->bind(params_);
  for (auto& l : dec_) l->bind(params_);
  for (auto* v : {&enc_norm_, &dec_norm_})
    for (auto& l : *v)
      if (l) l->bind(params_);
}

json GazeGenerator::architecture(const GazeNetConfig& c) {
  auto conv = [](const std::string& name, int in, int out) {
    return json{{"name", name}, {"type", "conv2d"}, {"in_channels", in}, {"out_channels", out},
                {"kernel", 4},  {"stride", 2},      {"padding", 1}};
  };
  auto up = [](const std::string& name, int in, int out) {
    return json{{"name", name},      {"type", "conv_transpose2d"},
                {"in_channels", in}, {"out_channels", out},
                {"kernel", 4},       {"stride", 2},
                {"padding", 1}};
  };
  auto norm = [](const std::string& name, int channels) {
    return json{{"name", name}, {"type", "instance_norm"}, {"channels", channels}, {"eps", 1e-5}, {"affine", true}};
  };
  const json lrelu = {{"type", "leaky_relu"}, {"slope", leaky_slope}};
  const json relu = {{"type", "relu"}};
  const json dropout = {{"type", "dropout"}, {"p", dropout_p}, {"inference", "identity"}};
  json layers = json::array();
  for (int i = 0; i < levels; ++i) {
    const std::string name = "enc" + std::to_string(i + 1);
    layers.push_back(
        conv(name, i == 0 ? 1 : c.widths[static_cast<std::size_t>(i - 1)], c.widths[static_cast<std::size_t>(i)]));
    if (i >= 1 && i <= 3) layers.push_back(norm(name + "_norm", c.widths[static_cast<std::size_t>(i)]));
    layers.push_back(i == 4 ? relu : lrelu);
  }
  for (int i = levels - 1; i >= 0; --i) {
    const std::string name = "dec" + std::to_string(i + 1);
    if (i < 4) layers.push_back({{"type", "concat"}, {"skip", "enc" + std::to_string(i + 1)}, {"order", "skip, up"}});
    layers.push_back(up(name, dec_in_channels(c, i), dec_out_channels(c, i)));
    if (i >= 1) {
      layers.push_back(norm(name + "_norm", dec_out_channels(c, i)));
      layers.push_back(relu);
      if (i >= 3) layers.push_back(dropout);
    } else {
      layers.push_back({{"type", "sigmoid"}});
    }
  }
  return json{{"name", "unet-gaze"},
              {"input", {1, c.height, c.width}},
              {"output", {1, c.height, c.width}},
              {"widths", c.widths},
              {"layers", layers}};
}

Tensor GazeGenerator::activation(int i) {
  const Shape s = enc_shape_[static_cast<std::size_t>(i)];
  return (i >= 1 && i <= 3) ? t(enorm_[static_cast<std::size_t>(i)], s) : t(econv_[static_cast<std::size_t>(i)], s);
}

void GazeGenerator::ensure(int n, bool backward) {
  const int H = config_.height, W = config_.width;
  for (std::size_t i = 0; i < levels; ++i) {
    const int li = static_cast<int>(i);
    in_shape_[i] = {n, i == 0 ? 1 : config_.widths[i - 1], H >> li, W >> li};
    enc_shape_[i] = {n, config_.widths[i], H >> (li + 1), W >> (li + 1)};
    dec_out_shape_[i] = {n, dec_out_channels(config_, li), H >> li, W >> li};
    cat_shape_[i] = {n, 2 * config_.widths[i], H >> (li + 1), W >> (li + 1)};
  }
  for (std::size_t i = 0; i < levels; ++i) {
    xpad_[i].ensure(pad_.output_shape(in_shape_[i]).size());
    econv_[i].ensure(enc_shape_[i].size());
    enorm_[i].ensure(enc_shape_[i].size());
    dconv_[i].ensure(dec_out_shape_[i].size());
    dnorm_[i].ensure(dec_out_shape_[i].size());
    cat_[i].ensure(cat_shape_[i].size());
    if (!backward) continue;
    g_xpad_[i].ensure(pad_.output_shape(in_shape_[i]).size());
    g_econv_[i].ensure(enc_shape_[i].size());
    g_act_[i].ensure(enc_shape_[i].size());
    g_skip_[i].ensure(enc_shape_[i].size());
    g_dconv_[i].ensure(dec_out_shape_[i].size());
    g_dnorm_[i].ensure(dec_out_shape_[i].size());
    g_cat_[i].ensure(cat_shape_[i].size());
  }
}

void GazeGenerator::reserve(int batch) { ensure(batch, true); }

ConstTensor GazeGenerator::forward(ConstTensor images, const DropoutControl& dropout) {
  const int n = images.shape.n;
  GD_CHECK(images.shape == input_shape(n), "gaze generator input must be (N,1,H,W)");
  ensure(n, false);
  n_ = n;
  images_ = images;
  ThreadPool& pool = *pool_;
  for (int i = 0; i < levels; ++i) {
    const std::size_t k = static_cast<std::size_t>(i);
    const ConstTensor x = i == 0 ? images : ConstTensor(activation(i - 1));
    Tensor xp = t(xpad_[k], pad_.output_shape(in_shape_[k])), c = t(econv_[k], enc_shape_[k]);
    pad_.forward(x, xp, pool);
    enc_[k]->forward(xp, c, pool);
    if (i >= 1 && i <= 3) {
      Tensor a = t(enorm_[k], enc_shape_[k]);
      enc_norm_[k]->forward(c, a, pool);
      lrelu_.forward(a, a, pool);
    } else if (i == 0) {
      lrelu_.forward(c, c, pool);
    } else {
      relu_.forward(c, c, pool);
    }
  }
  drop5_.configure(dropout);
  drop4_.configure(dropout);
  for (int i = levels - 1; i >= 0; --i) {
    const std::size_t k = static_cast<std::size_t>(i);
    const ConstTensor in = i == 4 ? ConstTensor(activation(4)) : ConstTensor(t(cat_[k], cat_shape_[k]));
    Tensor c = t(dconv_[k], dec_out_shape_[k]), a = t(dnorm_[k], dec_out_shape_[k]);
    dec_[k]->forward(in, c, pool);
    if (i == 0) {
      sigmoid_.forward(c, a, pool);
      break;
    }
    dec_norm_[k]->forward(c, a, pool);
    relu_.forward(a, a, pool);
    if (i == 4) drop5_.forward(a, a, pool);
    if (i == 3) drop4_.forward(a, a, pool);
    concat_.forward(activation(i - 1), a, t(cat_[k - 1], cat_shape_[k - 1]), pool);
  }
  backward_ready_ = true;
  return t(dnorm_[0], dec_out_shape_[0]);
}

void GazeGenerator::backward(ConstTensor dmaps) {
  GD_CHECK(backward_ready_, "gaze generator backward without a forward");
  const int n = n_;
  GD_CHECK(dmaps.shape == input_shape(n), "gaze generator dL/dmaps must be (N,1,H,W)");
  ensure(n, true);
  ThreadPool& pool = *pool_;
  sigmoid_.backward(t(dconv_[0], dec_out_shape_[0]), t(dnorm_[0], dec_out_shape_[0]), dmaps,
                    t(g_dconv_[0], dec_out_shape_[0]), pool);
  // The decoder, from dec1 up to dec5.
  for (int i = 0; i < levels; ++i) {
    const std::size_t k = static_cast<std::size_t>(i);
    const ConstTensor in = i == 4 ? ConstTensor(activation(4)) : ConstTensor(t(cat_[k], cat_shape_[k]));
    Tensor g_in = i == 4 ? t(g_act_[4], enc_shape_[4]) : t(g_cat_[k], cat_shape_[k]);
    dec_[k]->backward(in, t(dconv_[k], dec_out_shape_[k]), t(g_dconv_[k], dec_out_shape_[k]), g_in, pool);
    if (i == 4) break;
    // cat(a_i, u_{i+1}): the skip's share, and the gradient of dec(i+2)'s activated output.
    const std::size_t u = k + 1;
    Tensor g_u = t(g_dnorm_[u], dec_out_shape_[u]);
    concat_.backward(g_in, t(g_skip_[k], enc_shape_[k]), g_u, pool);
    const Tensor a = t(dnorm_[u], dec_out_shape_[u]);
    if (u == 4) drop5_.backward(a, a, g_u, g_u, pool);
    if (u == 3) drop4_.backward(a, a, g_u, g_u, pool);
    relu_.backward(a, a, g_u, g_u, pool);
    dec_norm_[u]->backward(t(dconv_[u], dec_out_shape_[u]), a, g_u, t(g_dconv_[u], dec_out_shape_[u]), pool);
  }
  // The encoder, from enc5 down to enc1; each a_i (i < 4) also receives its skip's gradient.
  for (int i = levels - 1; i >= 0; --i) {
    const std::size_t k = static_cast<std::size_t>(i);
    Tensor g = t(g_act_[k], enc_shape_[k]);
    const Tensor a = activation(i);
    if (i == 4)
      relu_.backward(a, a, g, g, pool);
    else
      lrelu_.backward(a, a, g, g, pool);
    Tensor g_conv = g;
    if (i >= 1 && i <= 3) {
      g_conv = t(g_econv_[k], enc_shape_[k]);
      enc_norm_[k]->backward(t(econv_[k], enc_shape_[k]), a, g, g_conv, pool);
    }
    const Shape padded = pad_.output_shape(in_shape_[k]);
    const ConstTensor x = i == 0 ? images_ : ConstTensor(activation(i - 1));
    enc_[k]->backward(t(xpad_[k], padded), t(econv_[k], enc_shape_[k]), g_conv,
                      i == 0 ? Tensor{} : t(g_xpad_[k], padded), pool);
    if (i == 0) break;
    Tensor g_prev = t(g_act_[k - 1], enc_shape_[k - 1]);
    pad_.backward(x, {}, t(g_xpad_[k], padded), g_prev, pool);
    const float* skip = g_skip_[k - 1].data();
    for (std::size_t j = 0; j < g_prev.size(); ++j) g_prev.data[j] += skip[j];
  }
}

// ---------------------------------------------------------------------------------------------------
// Discriminator

PatchDiscriminator::PatchDiscriminator(ThreadPool& pool, GazeNetConfig config, std::uint64_t init_seed)
    : pool_(&pool), config_(config) {
  GD_CHECK(check_gaze_net_config(config).empty(), "gaze network config (check_gaze_net_config first)");
  const auto& d = config_.disc_widths;
  conv_.push_back(std::make_unique<Conv2D>(params_, "conv1", 2, d[0], 4, 2));
  conv_.push_back(std::make_unique<Conv2D>(params_, "conv2", d[0], d[1], 4, 2));
  norm_.push_back(nullptr);
  norm_.push_back(std::make_unique<InstanceNorm2D>(params_, "conv2_norm", d[1]));
  conv_.push_back(std::make_unique<Conv2D>(params_, "conv3", d[1], d[2], 4, 2));
  norm_.push_back(std::make_unique<InstanceNorm2D>(params_, "conv3_norm", d[2]));
  conv_.push_back(std::make_unique<Conv2D>(params_, "conv4", d[2], 1, 4, 1));
  norm_.push_back(nullptr);
  params_.allocate();
  for (auto& c : conv_) c->bind(params_);
  for (auto& m : norm_)
    if (m) m->bind(params_);
  init_uniform_fan_in(params_, init_seed);
  for (auto& m : norm_)
    if (m) m->reset_parameters();
}

Shape PatchDiscriminator::output_shape(int n) const { return {n, 1, config_.height / 8 - 1, config_.width / 8 - 1}; }

ConstTensor PatchDiscriminator::forward(ConstTensor images, ConstTensor maps) {
  const int n = images.shape.n, H = config_.height, W = config_.width;
  GD_CHECK(images.shape == Shape({n, 1, H, W}) && maps.shape == images.shape, "discriminator inputs (N,1,H,W)");
  ThreadPool& pool = *pool_;
  n_ = n;
  Shape s{n, 2, H, W};
  Tensor pair = pair_.tensor(s);
  concat_.forward(images, maps, pair, pool);
  ConstTensor x = pair;
  for (std::size_t k = 0; k < 4; ++k) {
    in_shape_[k] = x.shape;
    out_shape_[k] = conv_[k]->output_shape(pad_.output_shape(x.shape));
    Tensor xp = xpad_[k].tensor(pad_.output_shape(x.shape)), c = conv_out_[k].tensor(out_shape_[k]);
    pad_.forward(x, xp, pool);
    conv_[k]->forward(xp, c, pool);
    if (k == 3) break;
    Tensor a = c;
    if (norm_[k]) {
      a = norm_out_[k].tensor(out_shape_[k]);
      norm_[k]->forward(c, a, pool);
    }
    lrelu_.forward(a, a, pool);
    x = a;
  }
  backward_ready_ = true;
  return {conv_out_[3].data(), out_shape_[3]};
}

void PatchDiscriminator::backward(ConstTensor dlogits, Tensor dmaps) { backward(dlogits, dmaps, true); }

void PatchDiscriminator::backward_maps_only(ConstTensor dlogits, Tensor dmaps) {
  GD_CHECK(!dmaps.empty(), "discriminator backward_maps_only needs dmaps");
  backward(dlogits, dmaps, false);
}

void PatchDiscriminator::backward(ConstTensor dlogits, Tensor dmaps, bool weight_gradients) {
  GD_CHECK(backward_ready_, "discriminator backward without a forward");
  GD_CHECK(dlogits.shape == out_shape_[3], "discriminator dL/dlogits shape");
  ThreadPool& pool = *pool_;
  ConstTensor g = dlogits;
  for (int kk = 3; kk >= 0; --kk) {
    const std::size_t k = static_cast<std::size_t>(kk);
    const Shape padded = pad_.output_shape(in_shape_[k]);
    Tensor c{conv_out_[k].data(), out_shape_[k]};
    ConstTensor g_conv = g;
    if (k < 3) {
      // g is dL/d(activation k): through LeakyReLU (in place), then the norm.
      Tensor a = norm_[k] ? Tensor{norm_out_[k].data(), out_shape_[k]} : c;
      Tensor ga{g_act_[k].data(), out_shape_[k]};
      lrelu_.backward(a, a, ga, ga, pool);
      g_conv = ga;
      if (norm_[k]) {
        Tensor gc = g_conv_[k].tensor(out_shape_[k]);
        norm_[k]->backward(c, a, ga, gc, pool);
        g_conv = gc;
      }
    }
    const bool need_input = k > 0 || !dmaps.empty();
    Tensor g_xp = need_input ? g_xpad_[k].tensor(padded) : Tensor{};
    if (weight_gradients)
      conv_[k]->backward({xpad_[k].data(), padded}, c, g_conv, g_xp, pool);
    else
      conv_[k]->backward_input({xpad_[k].data(), padded}, g_conv, g_xp, pool);
    if (!need_input) break;
    if (k > 0) {
      Tensor g_prev = g_act_[k - 1].tensor(in_shape_[k]);
      pad_.backward({nullptr, in_shape_[k]}, {}, g_xp, g_prev, pool);
      g = g_prev;
    } else {
      Tensor g_pair = g_pair_.tensor(in_shape_[0]);
      pad_.backward({nullptr, in_shape_[0]}, {}, g_xp, g_pair, pool);
      GD_CHECK(dmaps.shape == Shape({n_, 1, config_.height, config_.width}), "discriminator dL/dmaps shape");
      concat_.backward(g_pair, Tensor{}, dmaps, pool);
    }
  }
}

}  // namespace gd::nn
