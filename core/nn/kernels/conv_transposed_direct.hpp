// A stride-2 transposed convolution (torch's ConvTranspose2d: x (Cin,H,W), weight (Cin,Cout,K,K),
// padding p, y (Cout,OH,OW), OH = 2(H-1) - 2p + K) on the direct kernels' tap micro-kernel
// (conv_direct.hpp) instead of a GEMM and a col2im scatter.
//
// Output row oy and column phase b (the columns ox = 2j + b) is a stride-1 convolution of x: the
// sum over the taps (ci, kh, kw) for which ih = (oy + p - kh) / 2 and dj = (b + p - kw) / 2 are
// integers, 0 <= ih < H, of W[ci][co][kh][kw] * x[ci][ih][j + dj]. So 16 outputs j of one phase
// row are one vector, a block of rc output channels stays in registers, and the two phase rows of
// an output row are interleaved at the end (as the convolution's input gradient, of which this is the
// same computation cropped to the padding). x is read from a copy whose rows are padded with zeros
// on both sides, so that j + dj never leaves the row.
//
// Layouts (per sample):
//   xp (Cin, H, xw): xp[ci][ih][xl + iw] = x[ci][ih][iw], 0 elsewhere.
//   packed weights wp[cb][(ci*K+kh)*K+kw][rc] = W[ci][cb*rc + r][kh][kw] (0 past Cout).
#pragma once
#include <cstddef>
#include <vector>

#include "core/nn/kernels/conv_direct.hpp"

namespace gd::nn::kernels {

struct TransposedPlan {
  int in_channels = 1, in_h = 1, in_w = 1, out_channels = 1, kernel = 1, padding = 0;
  int out_h = 1, out_w = 1;
  int nv = 0;               // 16-float vectors per output phase row: ceil(ceil(OW/2)/16)
  int xl = 0, xw = 0;       // left zero pad of an xp row, floats per xp row
  int rc = 0;               // output channels per register block
  int cblocks = 0;          // ceil(Cout/rc)
  std::vector<int> begin;   // (2*OH + 1): taps of output row oy, phase b at [begin[2*oy+b], begin[2*oy+b+1])
  std::vector<int> src, w;  // per tap: offset into xp, weight row (ci*K+kh)*K+kw

  std::size_t xp_floats() const { return static_cast<std::size_t>(in_channels) * in_h * xw; }
  std::size_t w_floats() const { return static_cast<std::size_t>(cblocks) * rc * in_channels * kernel * kernel; }
  std::size_t scratch_floats() const { return static_cast<std::size_t>(2) * rc * nv * 16; }  // both phases
  // The share of the vector lanes that compute outputs (the rest are rounding to whole vectors).
  double lane_use() const { return static_cast<double>((out_w + 1) / 2) / (nv * 16); }
};

// The plan of a stride-2 transposed convolution; padding < kernel, OH and OW > 0.
TransposedPlan make_transposed_plan(int in_channels, int in_h, int in_w, int out_channels, int kernel, int padding);
void pack_transposed_weights(const TransposedPlan& p, const float* w, float* wp);
// One sample x (Cin,H,W) -> xp (xp_floats).
void pad_transposed_input(const TransposedPlan& p, const float* x, float* xp);
// y (Cout,OH,OW) = the transposed convolution of one sample + bias (nullptr: none). scratch:
// scratch_floats.
void transposed_forward(const TransposedPlan& p, Isa isa, const float* xp, const float* wp, const float* bias, float* y,
                        float* scratch);

}  // namespace gd::nn::kernels
