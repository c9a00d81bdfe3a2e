// SPDX-License-Identifier: BSD-3-Clause
// Registers a source image to a reference image through the reference's ground-truth depth: the source pose
// that makes the warped source look most like the reference (6 degrees of freedom, with a brightness gain and
// bias), by robust non-linear least squares (Ceres) from coarse to fine. Real RGB-D ground truth registers its
// images only to a few pixels (TUM: the colour frames, the depth frames and the motion-capture poses are taken at
// slightly different times by a moving camera), which at two-view disparities is several per cent of depth; the
// evaluator refines the pose so that "within 1 % / 2 %" measures the stereo method, not the registration.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace mvs {

struct PhotometricPoseRefinementOptions {
  std::vector<double> blur_sigmas = {4.0, 2.0, 1.0};  // coarse to fine (pixels); one solve per level
  double textured_fraction = 0.3;  // the pixels with depth whose blurred reference gradient is in this top share
  int pixel_stride = 2;            // every n-th textured pixel in rows and columns takes part
  int border = 16;                 // pixels projecting closer to the source's border are left out
  double huber_delta = 10.0;       // grey levels
  int max_iterations = 50;         // per level

  void Check() const;  // throws std::invalid_argument
};

struct PhotometricPoseRefinementResult {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  // the refined source pose: x_source = R x_world + t
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  double rotation_change_deg = 0;  // of the source's orientation
  double translation_change = 0;   // of the source's camera centre, scene units
  // Median |reference - gain * source - bias| on the finest level's pixels, grey levels: at the input pose (with
  // the brightness fitted) and at the refined one.
  double initial_residual = 0;
  double final_residual = 0;
  int num_pixels = 0;  // residuals at the finest level
};

// `reference_gray` and `source_gray`: CV_8U or CV_32F single-channel images; `reference_depth`: CV_32F camera z
// at the reference image size, <= 0 where unknown. Integer pixel coordinates are pixel centres in both images
// (any fixed convention works, as long as both K use it). Throws std::invalid_argument when the inputs do not fit
// or too few textured pixels project into the source.
PhotometricPoseRefinementResult RefineSourcePose(const cv::Mat& reference_gray, const cv::Mat& reference_depth,
                                                 const Eigen::Matrix3d& reference_K, const Eigen::Matrix3d& reference_R,
                                                 const Eigen::Vector3d& reference_t, const cv::Mat& source_gray,
                                                 const Eigen::Matrix3d& source_K, const Eigen::Matrix3d& source_R,
                                                 const Eigen::Vector3d& source_t,
                                                 const PhotometricPoseRefinementOptions& options = {});

}  // namespace mvs
