// SPDX-License-Identifier: BSD-3-Clause
// Self-supervision from images and poses alone (no depth label): each source is warped into the reference through
// the predicted depth, and the loss is the robust photometric error of the best-matching source per pixel (SSIM
// and L1, as in Monodepth2 and the unsupervised MVSNet work; the minimum over the sources leaves out the ones that
// are occluded there), plus an edge-aware smoothness of the mean-normalised inverse depth. Used by the trainer for
// unlabelled real photographs (TrainerOptions::unlabelled_loss); LibTorch types, so only the trainer includes it.
#pragma once

#include "pointmvsnet/point_mvsnet.h"

#include <torch/torch.h>

namespace mvs {

struct PhotometricLossOptions {
  double ssim_weight = 0.85;        // the rest is L1
  double smoothness_weight = 1e-3;  // of the edge-aware smoothness term
  void Check() const;               // throws std::invalid_argument
};

struct PhotometricLossTerms {
  torch::Tensor photometric;  // mean over the pixels some source sees
  torch::Tensor smoothness;
  torch::Tensor total;       // photometric + smoothness_weight * smoothness
  double seen_fraction = 0;  // of the map's pixels inside the reference's content with a source seeing them
};

// `depth` (B, 1, h, w): a stage's depth, its pixel (c, r) at input coordinates (c / scale, r / scale) (the
// network's convention, view_geometry.h); `input`: the batch the network ran on (normalised images, cameras).
// The images are box-filtered to the stage's scale before sampling, so a coarse stage compares what it can resolve.
PhotometricLossTerms PhotometricLoss(const torch::Tensor& depth, double scale, const ModelInput& input,
                                     const PhotometricLossOptions& options);

}  // namespace mvs
