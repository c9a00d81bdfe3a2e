// The classical baseline every network figure is measured against: fronto-parallel plane-sweep stereo with
// zero-mean normalised cross-correlation (NCC) over square windows, averaged over the source views that see
// the window, winner-take-all over the same depth planes the network sweeps, a sub-plane parabola fit and a
// confidence from the cost curve.
//
// Pixel convention: pixel (c, r) of an image is the point K^-1 [c, r, 1] of its camera (as in the network and
// in COLMAP's depth maps).
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <vector>

namespace mvs {

struct PlaneSweepView {
  cv::Mat image;  // 8-bit BGR or gray, or CV_32F gray
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  // world-to-camera
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
};

struct PlaneSweepOptions {
  int num_planes = 48;          // D, planes evenly spaced in depth between depth_min and depth_max (as the network)
  bool inverse_depth = false;   // space planes evenly in 1 / depth instead
  int window_radius = 3;        // (2r+1)^2 NCC window
  double min_texture_sigma = 1.0;  // 8-bit units: flatter reference windows get no depth (0)
  double min_ncc = -1.0;        // best mean NCC below this gets no depth
  double confidence_temperature = 0.1;  // of the softmax over NCC that gives the confidence

  void Check() const;  // throws std::invalid_argument
};

struct PlaneSweepResult {
  cv::Mat depth;       // CV_32F, reference size; 0 where no depth
  cv::Mat confidence;  // CV_32F in [0, 1]: softmax mass of the best plane and its two neighbours
  cv::Mat best_ncc;    // CV_32F, mean NCC at the winning plane (-1 where no source saw the window)
};

// The image as one float grey channel (8-bit BGR, BGRA or gray in; float gray passes through).
cv::Mat GrayFloatImage(const cv::Mat& image);
// Mean over the (2 radius + 1)^2 window of every pixel (borders reflected): the NCC's box sums.
cv::Mat WindowMean(const cv::Mat& image, int radius);
// Variance over the same windows, from their mean (WindowMean of the image); never negative.
cv::Mat WindowVariance(const cv::Mat& image, const cv::Mat& mean, int radius);
// Zero-mean NCC of every window of `reference` with the same window of `warped` (a source resampled onto the
// reference's pixels); the reference's window mean and variance are passed in since every warp reuses them.
cv::Mat WindowNcc(const cv::Mat& reference, const cv::Mat& reference_mean, const cv::Mat& reference_variance,
                  const cv::Mat& warped, int radius);

// Depth planes the sweep tests, nearest first.
std::vector<double> PlaneSweepDepths(double depth_min, double depth_max, const PlaneSweepOptions& options);

// Throws std::invalid_argument when there is no source, an image is empty or the depth range is not 0 < min < max.
PlaneSweepResult PlaneSweepStereo(const PlaneSweepView& reference, const std::vector<PlaneSweepView>& sources,
                                  double depth_min, double depth_max, const PlaneSweepOptions& options = {});

}  // namespace mvs
