// SPDX-License-Identifier: BSD-3-Clause
// Makes training images look like photographs of one scene taken one after the other: each view of a sample gets
// its own exposure, white balance, tone curve, vignetting, defocus or motion blur, sensor noise and JPEG
// compression. The renderer gives a scene one exposure, noise and blur; real cameras change these per frame, and
// a matching cost that was trained on identical views compares brightness instead of structure.
// Geometry is never changed, so the ground truth stays exact.
#pragma once

#include "pointmvsnet/synthetic/random.h"

#include <opencv2/core.hpp>

namespace mvs {

struct PhotometricAugmentationOptions {
  double probability = 0.8;                // of a view being augmented at all
  double max_exposure_change = 0.35;       // gain drawn log-uniformly in [1/(1+x), 1+x]
  double max_white_balance_change = 0.12;  // per-channel gain in [1-x, 1+x]
  double max_gamma_change = 0.25;          // tone curve v^g, g in [1-x, 1+x]
  double max_vignetting = 0.35;            // brightness lost at the corners, drawn in [0, x]
  double blur_probability = 0.3;
  double max_blur_sigma = 1.2;  // Gaussian, pixels
  double motion_blur_probability = 0.15;
  int max_motion_blur_length = 5;  // pixels, along a random direction
  double max_noise_sigma = 5.0;    // 8-bit units: shot-like noise scaled by sqrt(v / 255)
  double jpeg_probability = 0.5;
  int min_jpeg_quality = 35;

  void Check() const;  // throws std::invalid_argument naming the field
};

// One view's augmentation of an 8-bit BGR (or gray) image; `random` drives every draw, so one seed gives one
// result. Returns a new image of the same size and type.
cv::Mat AugmentPhotometrically(const cv::Mat& image, const PhotometricAugmentationOptions& options, Random* random);

}  // namespace mvs
