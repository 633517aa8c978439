// sgemm over Eigen: Eigen::Map views over our buffers (no copies), noalias() products.
// GCC 12 warns falsely (-Wmaybe-uninitialized on __Y in avx512fintrin.h) inside Eigen's AVX-512
// transpose helpers when they are inlined here; the warning is about the intrinsics' own code.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <Eigen/Core>

#include "core/nn/check.hpp"
#include "core/nn/kernels/gemm.hpp"

namespace gd::nn::kernels {

namespace {
using MatR = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using ConstMap = Eigen::Map<const MatR, Eigen::Unaligned, Eigen::OuterStride<>>;
using Map = Eigen::Map<MatR, Eigen::Unaligned, Eigen::OuterStride<>>;

template <class A, class B>
void product(const A& a, const B& b, float beta, Map& c) {
  if (beta == 0.0f)
    c.noalias() = a * b;
  else
    c.noalias() += a * b;
}
}  // namespace

void sgemm(bool transpose_a, bool transpose_b, int m, int n, int k, const float* a, int lda, const float* b, int ldb,
           float beta, float* c, int ldc) {
  GD_CHECK(beta == 0.0f || beta == 1.0f, "sgemm supports beta 0 or 1");
  if (m == 0 || n == 0) return;
  Map cm(c, m, n, Eigen::OuterStride<>(ldc));
  if (k == 0) {
    if (beta == 0.0f) cm.setZero();
    return;
  }
  ConstMap am(a, transpose_a ? k : m, transpose_a ? m : k, Eigen::OuterStride<>(lda));
  ConstMap bm(b, transpose_b ? n : k, transpose_b ? k : n, Eigen::OuterStride<>(ldb));
  if (!transpose_a && !transpose_b)
    product(am, bm, beta, cm);
  else if (!transpose_a && transpose_b)
    product(am, bm.transpose(), beta, cm);
  else if (transpose_a && !transpose_b)
    product(am.transpose(), bm, beta, cm);
  else
    product(am.transpose(), bm.transpose(), beta, cm);
}

}  // namespace gd::nn::kernels

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
