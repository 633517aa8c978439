// AVX-512 micro-kernels of conv_direct (see conv_direct_micro.hpp). Compiled in only when the
// compiler targets AVX-512 (-march=native on the build machine); otherwise the lookups return nullptr
// and conv_direct runs its portable kernels. Templates on the register block; the tables hold every
// block that fits the 32 zmm registers (accumulators + the loaded vectors).
#include <array>
#include <utility>

#include "core/nn/kernels/conv_direct_micro.hpp"

#ifdef __AVX512F__
// GCC 12 warns falsely (-Wuninitialized on __Y in avx512fintrin.h) inside _mm512_reduce_add_ps; the
// warning is about the intrinsic's own code (as in gemm_eigen.cpp).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <immintrin.h>
#endif

namespace gd::nn::kernels {

#ifdef __AVX512F__

namespace {

constexpr bool tap_fits(int nv, int rc) { return nv * rc + nv <= 31; }
constexpr bool w_fits(int rcw, int kb) { return (kb + 1) * rcw <= 30; }

template <int NV, int RC>
void tap_avx512(const float* base, const int* src, const int* w, int taps, const float* wp, const TapOut& out) {
  __m512 acc[RC][NV];
#pragma GCC unroll 32
  for (int r = 0; r < RC; ++r)
#pragma GCC unroll 4
    for (int v = 0; v < NV; ++v) acc[r][v] = _mm512_setzero_ps();
  for (int t = 0; t < taps; ++t) {
    const float* s = base + src[t];
    const float* ww = wp + static_cast<long>(w[t]) * RC;
    __m512 x[NV];
#pragma GCC unroll 4
    for (int v = 0; v < NV; ++v) x[v] = _mm512_loadu_ps(s + 16 * v);
#pragma GCC unroll 32
    for (int r = 0; r < RC; ++r) {
      const __m512 b = _mm512_set1_ps(ww[r]);
#pragma GCC unroll 4
      for (int v = 0; v < NV; ++v) acc[r][v] = _mm512_fmadd_ps(b, x[v], acc[r][v]);
    }
  }
  const __m512 zero = _mm512_setzero_ps();
#pragma GCC unroll 32
  for (int r = 0; r < RC; ++r) {
    if (r >= out.rows) break;
    const __m512 bias = out.bias ? _mm512_set1_ps(out.bias[r]) : zero;
    float* d = out.dst + r * out.stride;
#pragma GCC unroll 4
    for (int v = 0; v < NV; ++v) {
      __m512 y = _mm512_add_ps(acc[r][v], bias);
      if (out.relu) y = _mm512_max_ps(y, zero);
      const int lanes = out.cols - 16 * v;
      if (lanes >= 16)
        _mm512_storeu_ps(d + 16 * v, y);
      else if (lanes > 0)
        _mm512_mask_storeu_ps(d + 16 * v, static_cast<__mmask16>((1u << lanes) - 1), y);
    }
  }
}

// The horizontal sums of 16 vectors in one: a transposed tree of 15 adds. Each level adds the same
// lanes as _mm512_reduce_add_ps does (i + (i+8), then + 4, + 2, + 1), so every sum has its bits;
// the sum of v[i] lands in lane tree_lane(i).
constexpr int tree_lane(int vector) { return vector % 4 * 4 + vector / 4; }  // its own inverse
inline __m512 sum16(const __m512* v) {
  __m512 s1[8], s2[4], s3[2];
#pragma GCC unroll 8
  for (int i = 0; i < 8; ++i)
    s1[i] = _mm512_add_ps(_mm512_shuffle_f32x4(v[2 * i], v[2 * i + 1], 0x44),
                          _mm512_shuffle_f32x4(v[2 * i], v[2 * i + 1], 0xEE));
#pragma GCC unroll 4
  for (int i = 0; i < 4; ++i)
    s2[i] = _mm512_add_ps(_mm512_shuffle_f32x4(s1[2 * i], s1[2 * i + 1], 0x88),
                          _mm512_shuffle_f32x4(s1[2 * i], s1[2 * i + 1], 0xDD));
#pragma GCC unroll 2
  for (int i = 0; i < 2; ++i)
    s3[i] = _mm512_add_ps(_mm512_shuffle_ps(s2[2 * i], s2[2 * i + 1], 0x44),
                          _mm512_shuffle_ps(s2[2 * i], s2[2 * i + 1], 0xEE));
  return _mm512_add_ps(_mm512_shuffle_ps(s3[0], s3[1], 0x88), _mm512_shuffle_ps(s3[0], s3[1], 0xDD));
}

// For row r of a RCW x KB block whose sums are in two tree outputs (sums 0..15, 16..31): the
// _mm512_permutex2var_ps indices that bring sum (r, c) to lane c.
template <int RCW, int KB>
struct RowGather {
  alignas(64) int idx[RCW][16] = {};
  constexpr RowGather() {
    for (int r = 0; r < RCW; ++r)
      for (int c = 0; c < KB; ++c) {
        const int i = r * KB + c;
        idx[r][c] = i / 16 * 16 + tree_lane(i % 16);
      }
  }
};

template <int RCW, int KB>
void weight_grad_avx512(const WeightGradArgs& a) {
  __m512 acc[RCW][KB];
#pragma GCC unroll 16
  for (int r = 0; r < RCW; ++r)
#pragma GCC unroll 8
    for (int c = 0; c < KB; ++c) acc[r][c] = _mm512_setzero_ps();
  for (int n = 0; n < a.count; ++n) {
    const float* xs = a.xph + n * a.xstride;
    const float* dr = a.dyb + n * a.dystride;
    for (int oy = 0; oy < a.oh; ++oy) {
      const float* xr = xs + oy * a.xrow;
      for (int v = 0; v < a.nv; ++v, dr += RCW * 16) {
        __m512 d[RCW];
#pragma GCC unroll 16
        for (int r = 0; r < RCW; ++r) d[r] = _mm512_loadu_ps(dr + r * 16);
#pragma GCC unroll 8
        for (int c = 0; c < KB; ++c) {
          const __m512 x = _mm512_loadu_ps(xr + a.xkw[c] + 16 * v);
#pragma GCC unroll 16
          for (int r = 0; r < RCW; ++r) acc[r][c] = _mm512_fmadd_ps(d[r], x, acc[r][c]);
        }
      }
    }
  }
  static_assert(RCW * KB <= 32, "two tree outputs hold at most 32 sums");
  constexpr int n = RCW * KB;
  static constexpr RowGather<RCW, KB> gather;
  __m512 flat[32];
#pragma GCC unroll 32
  for (int i = 0; i < 32; ++i) flat[i] = i < n ? acc[i / KB][i % KB] : _mm512_setzero_ps();
  const __m512 lo = sum16(flat), hi = n > 16 ? sum16(flat + 16) : _mm512_setzero_ps();
  const __mmask16 cols = static_cast<__mmask16>((1u << KB) - 1);
#pragma GCC unroll 16
  for (int r = 0; r < RCW; ++r) {
    if (r >= a.rows) break;
    float* d = a.dw + r * a.dw_row;
    const __m512 sum = _mm512_permutex2var_ps(lo, _mm512_load_si512(gather.idx[r]), hi);
    _mm512_mask_storeu_ps(d, cols, _mm512_add_ps(_mm512_maskz_loadu_ps(cols, d), sum));
  }
}

template <int NV, int RC>
constexpr TapFn tap_entry() {
  if constexpr (tap_fits(NV, RC))
    return &tap_avx512<NV, RC>;
  else
    return nullptr;
}
template <int NV, int... R>
constexpr std::array<TapFn, sizeof...(R)> tap_row(std::integer_sequence<int, R...>) {
  return {tap_entry<NV, R + 1>()...};
}
constexpr std::array<std::array<TapFn, max_tap_rc>, max_tap_nv> tap_table = {
    tap_row<1>(std::make_integer_sequence<int, max_tap_rc>{}),
    tap_row<2>(std::make_integer_sequence<int, max_tap_rc>{}),
    tap_row<3>(std::make_integer_sequence<int, max_tap_rc>{}),
    tap_row<4>(std::make_integer_sequence<int, max_tap_rc>{})};

template <int RCW, int KB>
constexpr WeightGradFn w_entry() {
  if constexpr (w_fits(RCW, KB))
    return &weight_grad_avx512<RCW, KB>;
  else
    return nullptr;
}
template <int RCW, int... K>
constexpr std::array<WeightGradFn, sizeof...(K)> w_row(std::integer_sequence<int, K...>) {
  return {w_entry<RCW, K + 1>()...};
}
template <int... R>
constexpr std::array<std::array<WeightGradFn, max_w_kb>, sizeof...(R)> w_rows(std::integer_sequence<int, R...>) {
  return {w_row<R + 1>(std::make_integer_sequence<int, max_w_kb>{})...};
}
constexpr auto w_table = w_rows(std::make_integer_sequence<int, max_w_rc>{});

void split_row2_avx512(const float* src, int w, int pw, float* even, float* odd) {
  const __m512i idx_even = _mm512_setr_epi32(0, 2, 4, 6, 8, 10, 12, 14, 16, 18, 20, 22, 24, 26, 28, 30);
  const __m512i idx_odd = _mm512_setr_epi32(1, 3, 5, 7, 9, 11, 13, 15, 17, 19, 21, 23, 25, 27, 29, 31);
  int j = 0;
  for (; j + 16 <= pw && 2 * j + 32 <= w; j += 16) {
    const __m512 a = _mm512_loadu_ps(src + 2 * j), b = _mm512_loadu_ps(src + 2 * j + 16);
    _mm512_storeu_ps(even + j, _mm512_permutex2var_ps(a, idx_even, b));
    _mm512_storeu_ps(odd + j, _mm512_permutex2var_ps(a, idx_odd, b));
  }
  for (; j < pw; ++j) {
    even[j] = 2 * j < w ? src[2 * j] : 0.0f;
    odd[j] = 2 * j + 1 < w ? src[2 * j + 1] : 0.0f;
  }
}

void merge_row2_avx512(const float* even, const float* odd, int w, float* dst) {
  const __m512i idx_lo = _mm512_setr_epi32(0, 16, 1, 17, 2, 18, 3, 19, 4, 20, 5, 21, 6, 22, 7, 23);
  const __m512i idx_hi = _mm512_setr_epi32(8, 24, 9, 25, 10, 26, 11, 27, 12, 28, 13, 29, 14, 30, 15, 31);
  int j = 0;
  for (; 2 * j + 32 <= w; j += 16) {
    const __m512 e = _mm512_loadu_ps(even + j), o = _mm512_loadu_ps(odd + j);
    _mm512_storeu_ps(dst + 2 * j, _mm512_permutex2var_ps(e, idx_lo, o));
    _mm512_storeu_ps(dst + 2 * j + 16, _mm512_permutex2var_ps(e, idx_hi, o));
  }
  for (; 2 * j < w; ++j) {
    dst[2 * j] = even[j];
    if (2 * j + 1 < w) dst[2 * j + 1] = odd[j];
  }
}

}  // namespace

SplitRow2Fn avx512_split_row2() { return &split_row2_avx512; }
MergeRow2Fn avx512_merge_row2() { return &merge_row2_avx512; }

TapFn avx512_tap_kernel(int nv, int rc) {
  if (nv < 1 || nv > max_tap_nv || rc < 1 || rc > max_tap_rc) return nullptr;
  return tap_table[static_cast<std::size_t>(nv - 1)][static_cast<std::size_t>(rc - 1)];
}

WeightGradFn avx512_weight_grad_kernel(int rcw, int kb) {
  if (rcw < 1 || rcw > max_w_rc || kb < 1 || kb > max_w_kb) return nullptr;
  return w_table[static_cast<std::size_t>(rcw - 1)][static_cast<std::size_t>(kb - 1)];
}

#else

SplitRow2Fn avx512_split_row2() { return nullptr; }
MergeRow2Fn avx512_merge_row2() { return nullptr; }
TapFn avx512_tap_kernel(int, int) { return nullptr; }
WeightGradFn avx512_weight_grad_kernel(int, int) { return nullptr; }

#endif

}  // namespace gd::nn::kernels
