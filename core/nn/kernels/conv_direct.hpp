// Direct (im2col-free) convolution kernels specialised at run time for a geometry (PilotNet's five
// shapes in practice, any valid shape in general). Eigen's GEMM over im2col reaches about a
// third of the machine's peak on conv2; these kernels keep 16 output pixels of one output row per
// vector register and a block of output channels in registers, and read the input straight from a
// "phase-split" copy of the sample, so that a stride-s convolution becomes unit-stride vector loads.
//
// Layouts (per sample):
//   xph  (Cin, H, s, pw): xph[ci][y][ph][j] = x[ci][y][j*s + ph] for j*s+ph < W, 0 elsewhere.
//        Tap (ci,kh,kw) of output pixel (oy, ox) is xph[ci][oy*s+kh][kw%s][kw/s + ox].
//   dyp  (Cout, OH, dyw): dyp[co][oy][dyl + ox] = dy[co][oy][ox], 0 elsewhere (left pad dyl = (K-1)/s).
//   dyb  (Cpad/rcw, OH, nv, rcw, 16): dy blocked for the weight gradient, dyb[cb][oy][v][r][l] =
//        dy[cb*rcw + r][oy][16v + l], 0 past OW and Cout.
//   packed forward weights  wf[cb][(ci*K+kh)*K+kw][rc]      = W[cb*rc + r][ci][kh][kw] (0 past Cout)
//   packed dX weights       wx[ib][(co*K+kh)*K+kw][rci]    = W[co][ib*rci + r][kh][kw] (0 past Cin)
// Every output is the sum over a list of "taps" (source offset, weight row) of a register block
// acc[r][16*v] += w[tap][r] * src[tap][16*v]: the forward pass and the input gradient (a transposed
// convolution, one tap list per input row and phase) share that micro-kernel. The weight gradient is
// a reduction over pixels with its own micro-kernel.
//
// Two implementations of the micro-kernels: AVX-512 intrinsics (compiled when __AVX512F__ is defined,
// i.e. -march=native on an AVX-512 machine) and a portable scalar one. Both are exposed so that the
// tests check each against the reference implementation; `Isa::best` picks AVX-512 when compiled in.
#pragma once
#include <cstddef>
#include <vector>

#include "core/nn/kernels/conv2d_gemm.hpp"

namespace gd::nn::kernels {

enum class Isa { best, portable };

// True when the AVX-512 micro-kernels are compiled into this build.
bool avx512_compiled();

struct DirectPlan {
  ConvGeometry g;
  // forward
  int nv = 0;                       // 16-float vectors per output row, ceil(OW/16)
  int pw = 0;                       // floats per phase row of xph: nv*16 + (K-1)/s
  int rc = 0;                       // output channels per register block
  int cblocks = 0;                  // ceil(Cout/rc)
  std::vector<int> fwd_src, fwd_w;  // Cin*K*K taps: offset into xph (from row oy*s), weight row
  // input gradient
  int nvx = 0;                    // vectors per phase row of dx, ceil(ceil(W/s)/16)
  int dyl = 0;                    // left zero pad of a dyp row
  int dyw = 0;                    // floats per dyp row
  int rci = 0;                    // input channels per register block
  int ciblocks = 0;               // ceil(Cin/rci)
  std::vector<int> dx_begin;      // (H*s + 1): taps of input row y, phase ph at [dx_begin[y*s+ph], dx_begin[..+1])
  std::vector<int> dx_src, dx_w;  // offset into dyp, weight row
  // weight gradient
  int rcw = 0;   // output channels per register block
  int kb = 0;    // kernel columns per register block
  int cpad = 0;  // dyp channels: Cout rounded up to rcw

  std::size_t xph_floats() const { return static_cast<std::size_t>(g.in_channels) * g.in_h * g.stride * pw; }
  std::size_t dyp_floats() const { return static_cast<std::size_t>(g.out_channels) * g.out_h() * dyw; }
  std::size_t dyb_floats() const { return static_cast<std::size_t>(cpad) * g.out_h() * nv * 16; }
  std::size_t wf_floats() const { return static_cast<std::size_t>(cblocks) * rc * g.patch(); }
  std::size_t wx_floats() const {
    return static_cast<std::size_t>(ciblocks) * rci * g.out_channels * g.kernel * g.kernel;
  }
  // Scratch floats per thread (one register block's outputs, one input row's phases).
  std::size_t scratch_floats() const;
};

DirectPlan make_direct_plan(const ConvGeometry& g);

// Packs W (Cout,Cin,K,K) for the forward pass (wf, wf_floats) and for the input gradient (wx).
void pack_forward_weights(const DirectPlan& p, const float* w, float* wf);
void pack_dx_weights(const DirectPlan& p, const float* w, float* wx);

// One sample x (Cin,H,W) -> xph (xph_floats), one dy (Cout,OH,OW) -> dyp (dyp_floats).
void split_phases(const DirectPlan& p, const float* x, float* xph);
// The same for x * m, m (H,W) multiplying every channel (a dropout mask): bit for bit split_phases of
// the product, without writing it. row: W floats of scratch.
void split_phases_masked(const DirectPlan& p, const float* x, const float* m, float* xph, float* row);
// Two samples side by side, for short output rows: a sample's row (w floats, times its mask m when m
// is not nullptr) padded with zeros to pair_width(w, s), then the other's, form one input row of the
// plan p2 made for width 2 * pair_width. A convolution over these rows computes both samples: a's
// outputs are columns [0, OW) of each output row, b's [pair_width / s, pair_width / s + OW), each
// with the bits of its own convolution (the same taps in the same order). xb nullptr: zeros.
// row: 2 * pair_width floats of scratch.
int pair_width(int w, int stride);
void split_phases_pair(const DirectPlan& p2, int w, const float* xa, const float* ma, const float* xb, const float* mb,
                       float* xph, float* row);
void pad_output_gradient(const DirectPlan& p, const float* dy, float* dyp);
// Two samples' output gradients (Cout,OH,ow each) side by side for the pair plan p2: a's at columns
// [0, ow) of p2's output rows, b's at [pair_width / s, pair_width / s + ow), zeros between (the
// columns that the pair's forward pass throws away). direct_backward_input_pair then gives each
// sample the bits of its own input gradient: the same taps in the same order, reading zeros where
// the single sample reads its pads.
void pad_output_gradient_pair(const DirectPlan& p2, int ow, const float* dya, const float* dyb, float* dyp);
void block_output_gradient(const DirectPlan& p, const float* dy, float* dyb);

// y (Cout,OH,OW) = conv(x) + b, then max(0, .) when relu.
void direct_forward(const DirectPlan& p, Isa isa, const float* xph, const float* wf, const float* b, bool relu,
                    float* y);
// The same for the output channel blocks [cb0, cb1) only (of p.cblocks; each block's outputs are
// computed exactly as by direct_forward, so splitting a sample over threads changes no bit).
void direct_forward_blocks(const DirectPlan& p, Isa isa, const float* xph, const float* wf, const float* b, bool relu,
                           float* y, int cb0, int cb1);
// dx (Cin,H,W) = the input gradient of one sample (overwritten).
void direct_backward_input(const DirectPlan& p, Isa isa, const float* dyp, const float* wx, float* dx, float* scratch);
// The same for two samples side by side (the pair plan p2 of a layer of input width w, dyp from
// pad_output_gradient_pair): dxa and dxb (Cin,H,w each), written from the pair's rows directly.
void direct_backward_input_pair(const DirectPlan& p2, Isa isa, const float* dyp, const float* wx, int w, float* dxa,
                                float* dxb, float* scratch);
// dw (Cout,Cin,K,K) += sum over the `count` samples (xph and dyb each of their plan size, consecutive)
// of dy (x) x. Bias gradients are not included.
void direct_backward_weights(const DirectPlan& p, Isa isa, const float* xph, const float* dyb, int count, float* dw);

}  // namespace gd::nn::kernels
