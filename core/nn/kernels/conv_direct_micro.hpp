// The micro-kernels behind conv_direct (internal to core/nn/kernels): the tap kernel (a register block
// of rc rows x nv vectors of 16 outputs summed over a list of taps) and the weight-gradient kernel (a
// block of rcw output channels x kb kernel columns reduced over pixels). conv_direct.cpp holds the
// portable versions; conv_direct_avx512.cpp the AVX-512 ones (nullptr when not compiled in).
#pragma once
#include <algorithm>

#include "core/nn/kernels/conv_direct.hpp"

namespace gd::nn::kernels {

inline int ceil_div(int a, int b) { return (a + b - 1) / b; }
// The block size <= max_block that splits `total` into the fewest, most even blocks.
inline int balanced(int total, int max_block) { return ceil_div(total, ceil_div(total, std::max(1, max_block))); }

// Where a tap block's sums go: dst[r*stride + c] = f(sum(r, c) + bias[r]) for r < rows, c < cols
// (bias nullptr: no bias; f = max(0, .) when relu, else identity).
struct TapOut {
  float* dst;
  long stride;
  const float* bias;
  int rows, cols;
  bool relu;
};
// sum(r, 16*v + l) = sum_t wp[w[t]*rc + r] * base[src[t] + 16*v + l], r < rc, v < nv, l < 16, written
// as `out` says (the forward pass stores straight into the layer's output with bias and ReLU).
using TapFn = void (*)(const float* base, const int* src, const int* w, int taps, const float* wp, const TapOut& out);

struct WeightGradArgs {
  const float* xph;        // first sample's xph at (ci, kh, phase 0, j 0)
  const float* dyb;        // first sample's blocked dy at the channel block: [oy][v][r][16], r < rcw
  long xstride, dystride;  // floats between consecutive samples
  long xrow;               // floats between output rows in xph (s*s*pw)
  int count, oh, nv;
  int xkw[8];   // per kernel column of the block: (kw%s)*pw + kw/s
  float* dw;    // where sum(0, 0) is added
  long dw_row;  // floats between the output channels' rows of dw
  int rows;     // output channels of the block that exist (<= rcw)
};
// dw[r*dw_row + c] += sum(r, c), r < rows, c < kb, where sum(r, c) = the sum over samples, output
// rows oy, vectors v and lanes l of dyb[((oy*nv + v)*rcw + r)*16 + l] * xph[oy*xrow + xkw[c] + 16v + l].
using WeightGradFn = void (*)(const WeightGradArgs& a);

// Stride-2 phase split of one input row: even[j] = src[2j], odd[j] = src[2j+1] for 2j+1 < w (even
// also for 2j < w), j < pw; the rest of both rows 0.
using SplitRow2Fn = void (*)(const float* src, int w, int pw, float* even, float* odd);
SplitRow2Fn avx512_split_row2();
// The inverse for one dx row: dst[2j] = even[j] (2j < w), dst[2j+1] = odd[j] (2j+1 < w).
using MergeRow2Fn = void (*)(const float* even, const float* odd, int w, float* dst);
MergeRow2Fn avx512_merge_row2();
void merge_row2_portable(const float* even, const float* odd, int w, float* dst);
// The merge to use for isa: AVX-512 when asked for and compiled in, else the portable one.
inline MergeRow2Fn merge_row2_for(Isa isa) {
  const MergeRow2Fn f = isa == Isa::best ? avx512_merge_row2() : nullptr;
  return f ? f : &merge_row2_portable;
}

inline constexpr int max_tap_nv = 4, max_tap_rc = 28, max_w_rc = 15, max_w_kb = 5;

// The AVX-512 kernel for (nv, rc) or (rcw, kb); nullptr when AVX-512 is not compiled in or the block
// does not fit the register file.
TapFn avx512_tap_kernel(int nv, int rc);
WeightGradFn avx512_weight_grad_kernel(int rcw, int kb);

// Runs the tap block (nv vectors, rc rows) with the ISA asked for.
void run_taps(Isa isa, int nv, int rc, const float* base, const int* src, const int* w, int taps, const float* wp,
              const TapOut& out);

}  // namespace gd::nn::kernels
