// The Pix2Pix losses (Isola et al. 2017): L1 between the generated and the target map, and the
// conditional GAN's binary cross-entropy on the PatchGAN's logits. Both are means over every element of
// the batch (torch's reduction "mean"); accumulated in double.
#pragma once
#include "core/nn/tensor.hpp"

namespace gd::nn {

// mean |y - t| over y's elements (t: as many floats). When dy is not empty it receives
// weight * sign(y - t) / count (0 where y == t), overwritten.
double l1_loss(ConstTensor y, const float* target, Tensor dy, float weight = 1.0f);

// mean over the logits z of BCE(sigmoid(z), label) = max(z,0) - z*label + log(1 + exp(-|z|)), label 0 or 1
// (every patch of a real pair is "real", of a generated pair "fake"). dz (when not empty) receives
// weight * (sigmoid(z) - label) / count, overwritten.
double bce_with_logits_loss(ConstTensor z, float label, Tensor dz, float weight = 1.0f);

}  // namespace gd::nn
