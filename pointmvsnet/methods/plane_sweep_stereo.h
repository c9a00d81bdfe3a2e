// SPDX-License-Identifier: BSD-3-Clause
// The classical baseline every network figure is measured against: fronto-parallel plane-sweep stereo with
// zero-mean normalised cross-correlation (NCC) over square windows, averaged over the source views that see
// the window, winner-take-all over as many depth planes as the network sweeps in the same depth range (even in
// 1 / depth by default, the network's are even in depth), a sub-plane parabola fit and a confidence from the
// cost curve.
//
// Pixel convention: colmap_plugin/formats/camera.h (pixel (c, r) of an image is the point K^-1 [c, r, 1] of its
// camera).
#pragma once

#include "pointmvsnet/input_view.h"
#include "pointmvsnet/methods/semi_global_aggregation.h"

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <algorithm>
#include <string>
#include <vector>

namespace mvs {

// The default window's side as a share of the image's longest side: 19x19 at 640 px, 9x9 at 320. The real
// validation's fused F peaked near this share at both sizes (docs/quality.md, "The plane sweep's window").
constexpr double kPlaneSweepWindowShare = 0.03;
// The further windows of the defaults' sweep candidates (StereoOptions::extra_sweep_window_shares): 9x9 and 31x31
// at 640 px.
inline const std::vector<double> kDefaultExtraSweepWindowShares = {0.014, 0.048};

struct PlaneSweepOptions {
  int num_planes = 48;  // D planes between depth_min and depth_max
  // Planes evenly spaced in 1 / depth, i.e. in even steps of disparity (false: evenly in depth, as the network's).
  // Evenly in depth, a near surface moves several pixels from one plane to the next and its NCC peak falls
  // between them (docs/quality.md, "The plane sweep's planes", compares the two on the real validation).
  bool inverse_depth = true;
  int window_radius = -1;                        // (2r+1)^2 NCC window; -1: WindowRadiusFor the image's size
  double window_share = kPlaneSweepWindowShare;  // with window_radius -1: the window's side over the longest side
  double min_texture_sigma = 1.0;                // 8-bit units: flatter reference windows get no depth (0)
  double min_ncc = -1.0;                         // best mean NCC below this gets no depth
  double confidence_temperature = 0.1;           // of the softmax over NCC that gives the confidence
  // Semi-global aggregation of the costs (1 - NCC) / 2 before the winners are taken (semi_global_aggregation.h):
  // each pixel's plane is the aggregate's best; its parabola, confidence and best_ncc come from the NCC curve.
  bool semi_global = false;
  SemiGlobalOptions semi_global_options;
  // Keep every plane's NCC maps and take the winners after the sweep, as the semi-global aggregation must.
  // Without it the planes are folded into the winners as they are swept, which gives the same maps in a fraction
  // of the memory; benchmark_network holds the volumes as its baseline.
  bool hold_cost_volumes = false;

  // window_radius, or where it is -1 the radius whose window side is window_share of the longest side of
  // `image_size` (at least 2: 5x5).
  int WindowRadiusFor(const cv::Size& image_size) const;
  // "19x19 windows", or for -1 "windows of 3 % of the image's side" (window_share).
  std::string WindowDescription() const;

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
// The same from the pixel products (warped . warped, reference . warped), which windows of several sizes share: the
// same maps, bit for bit, as WindowNcc.
cv::Mat WindowNccOfProducts(const cv::Mat& reference_mean, const cv::Mat& reference_variance, const cv::Mat& warped,
                            const cv::Mat& warped_squared, const cv::Mat& reference_times_warped, int radius);
// WindowNcc where the window lies wholly inside the source (`seen`, CV_32F: 1 where the warp came from inside
// its image, 0 elsewhere, at every pixel of the window), `outside` elsewhere. One loop for the mask: OpenCV's
// masked operations are 20x its plain ones.
cv::Mat WindowNccWhereSeen(const cv::Mat& reference, const cv::Mat& reference_mean, const cv::Mat& reference_variance,
                           const cv::Mat& warped, const cv::Mat& seen, int radius, float outside);

// The pixels of each reference row that a homography warp took from inside the source: one run [first, last] a
// row (first > last where none). A homography maps the source's image (in front of its camera) onto a convex
// region of the reference, so a row meets it in one run, and a window lies wholly inside it exactly when its four
// corners do: four look-ups a window instead of a box sum of the mask.
struct SeenRuns {
  std::vector<int> first, last;  // per row
  int width = 0;                 // the mask's

  // Without warping a mask: `H` maps reference pixel (c, r, 1) to the source's homogeneous pixel; a pixel is seen
  // where its third coordinate is positive (in front of the source) and it lands, rounded to the nearest pixel as
  // cv::warpPerspective's INTER_NEAREST does, inside the source's image. Each row's run solved from the
  // inequalities, its ends checked pixel by pixel.
  static SeenRuns FromHomography(const cv::Matx33d& H, cv::Size source_size, cv::Size reference_size);
  // Whether every pixel of the (2 radius + 1)^2 window at (row, col), clipped to the image as the box sums'
  // reflected borders are, is seen.
  bool WindowInside(int row, int col, int radius) const {
    const int width_last = width - 1, height_last = static_cast<int>(first.size()) - 1;
    const int left = std::max(col - radius, 0), right = std::min(col + radius, width_last);
    const int top = std::max(row - radius, 0), bottom = std::min(row + radius, height_last);
    return first[top] <= left && right <= last[top] && first[bottom] <= left && right <= last[bottom];
  }
};
// WindowNcc where the window lies wholly inside the source by `seen`'s runs, `outside` elsewhere: the same maps as
// the mask's form (the mask's box mean > 0.999 is "every pixel seen" for windows of up to 999 pixels, 31x31).
cv::Mat WindowNccWhereSeen(const cv::Mat& reference, const cv::Mat& reference_mean, const cv::Mat& reference_variance,
                           const cv::Mat& warped, const SeenRuns& seen, int radius, float outside);

// Depth planes the sweep tests, nearest first.
std::vector<double> PlaneSweepDepths(double depth_min, double depth_max, const PlaneSweepOptions& options);

// Throws std::invalid_argument when there is no source, an image is empty or the depth range is not 0 < min < max.
PlaneSweepResult PlaneSweepStereo(const InputView& reference, const std::vector<InputView>& sources, double depth_min,
                                  double depth_max, const PlaneSweepOptions& options = {});

// The same sweep with several windows at once (options' window ignored): each plane's warps are made once and
// shared, so k windows cost less than k sweeps, and each result is exactly PlaneSweepStereo's with that window.
std::vector<PlaneSweepResult> PlaneSweepStereoWindows(const InputView& reference, const std::vector<InputView>& sources,
                                                      double depth_min, double depth_max,
                                                      const PlaneSweepOptions& options,
                                                      const std::vector<int>& window_radii);
// Bytes a sweep of `num_windows` windows at `size` holds besides its images: a few planes' maps and the winners
// per window, or with the semi-global aggregation (or hold_cost_volumes) every window's cost volume.
size_t PlaneSweepPassBytes(const cv::Size& size, const PlaneSweepOptions& options, size_t num_windows);

}  // namespace mvs
