// Conv2D kernels by im2col + GEMM in the (Cout x K)(K x pixels) orientation (docs/nn-speed.md: the other
// orientation collapses in Eigen). No padding, square kernel, equal strides. A "group" is a run of
// consecutive samples whose columns sit side by side in one GEMM, so that layers with few output
// pixels (conv4: 60, conv5: 18) still multiply wide enough matrices. These are the functions that
// the direct AVX-512 kernels replace; Conv2D (layers) owns threads and workspaces.
#pragma once

namespace gd::nn::kernels {

struct ConvGeometry {
  int in_channels = 1, in_h = 1, in_w = 1;
  int out_channels = 1, kernel = 1, stride = 1;
  int out_h() const { return (in_h - kernel) / stride + 1; }
  int out_w() const { return (in_w - kernel) / stride + 1; }
  int pixels() const { return out_h() * out_w(); }             // P
  int patch() const { return in_channels * kernel * kernel; }  // K
  int in_size() const { return in_channels * in_h * in_w; }
  int out_size() const { return out_channels * pixels(); }
};

// col (K x ld), columns [col0, col0 + P) <- the patches of one sample x (Cin,H,W).
// Row k = (ci*KH + kh)*KW + kw, column p = oh*OW + ow (torch's weight layout (Cout,Cin,KH,KW)).
void im2col(const ConvGeometry& g, const float* x, float* col, int ld, int col0);
// dx (Cin,H,W) += the patches in col (K x ld), columns [col0, col0 + P).
void col2im_add(const ConvGeometry& g, const float* col, int ld, int col0, float* dx);

// Workspace floats that the group functions need for `count` samples.
inline long conv_col_floats(const ConvGeometry& g, int count) {
  return static_cast<long>(g.patch()) * g.pixels() * count;
}
inline long conv_tmp_floats(const ConvGeometry& g, int count) {
  return count > 1 ? static_cast<long>(g.out_channels) * g.pixels() * count : 0;
}

// y[s] = W * im2col(x[s]) + b for the `count` samples at x (each in_size) -> y (each out_size).
// w (Cout x K), b (Cout). col: conv_col_floats, tmp: conv_tmp_floats.
void conv2d_forward_group(const ConvGeometry& g, const float* x, int count, const float* w, const float* b, float* y,
                          float* col, float* tmp);

// For the same samples and dy (each out_size): dw (Cout x K) += dy im2col(x)^T, db (Cout) += row sums of
// dy, and, when dx != nullptr, dx (each in_size) = col2im(W^T dy) (overwritten).
// col and dcol: conv_col_floats each, tmp: conv_tmp_floats.
void conv2d_backward_group(const ConvGeometry& g, const float* x, const float* dy, int count, const float* w, float* dw,
                           float* db, float* dx, float* col, float* tmp, float* dcol);

}  // namespace gd::nn::kernels
