// The regression loss of the driving network: MSE, mean over the batch (torch's F.mse_loss with
// reduction "mean" on (N,1)); MAE is reported beside it.
#pragma once
#include "core/nn/tensor.hpp"

namespace gd::nn {

struct LossValue {
  double mse = 0;  // (1/N) sum (y - t)^2
  double mae = 0;  // (1/N) sum |y - t|
};

// y (N,1,1,1) against targets (N floats). When dy is not empty it receives dL/dy = 2 (y - t) / M,
// M = mean_over, or N when 0: a part of a batch of M samples (a shard) gets its share of the mean's
// gradient.
LossValue mse_loss(ConstTensor y, const float* targets, Tensor dy, long mean_over = 0);

}  // namespace gd::nn
