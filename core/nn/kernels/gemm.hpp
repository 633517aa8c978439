// The one GEMM entry point of the NN engine (row-major, cblas-like): C = op(A) op(B) + beta*C with
// beta 0 or 1. Today it is Eigen 3.4 (single-threaded here; the layers parallelise over the batch).
// Hand-written kernels can replace it, or the conv/dense kernels that call it (docs/nn-speed.md).
#pragma once
#include <algorithm>

namespace gd::nn::kernels {

// op(A) is m x k, op(B) is k x n, C is m x n; lda/ldb/ldc are the row strides of A, B, C as stored.
// beta must be 0 (overwrite C) or 1 (accumulate into C).
void sgemm(bool transpose_a, bool transpose_b, int m, int n, int k, const float* a, int lda, const float* b, int ldb,
           float beta, float* c, int ldc);

// Samples per GEMM group of a convolution (forward or transposed) over `pixels` output pixels per
// sample: a group is made wide enough that one GEMM has at least 512 columns, but a batch gives at
// least 4 groups (work for both cores), and at most 32. Groups depend on the batch size only.
inline int gemm_group_size(int pixels, int batch) {
  constexpr int min_gemm_columns = 512, max_group = 32;
  const int want = (min_gemm_columns + pixels - 1) / pixels;
  return std::max(1, std::min({want, max_group, (batch + 3) / 4}));
}

}  // namespace gd::nn::kernels
