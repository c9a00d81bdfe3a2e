// SPDX-License-Identifier: BSD-3-Clause
// A third depth method, registered from the tests alone, to show that a method is one file: a fronto-parallel
// sweep of grey levels (per plane, each source warped by the plane's homography, the mean absolute difference over
// a square box; the best plane wins), with its own options (--FrontoParallelSweep.num_planes, .box_size). It knows
// nothing of the runner or the commands: what patch_match_stereo does with it (options, maps, record, filter,
// fusion.cfg) comes from the interfaces alone (method_interface_test.cc).
#include "pointmvsnet/methods/depth_method.h"
#include "pointmvsnet/methods/method_options_section.h"

#include <Eigen/Dense>
#include <opencv2/imgproc.hpp>

#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace mvs {
namespace {

struct FrontoParallelSweepOptions {
  int num_planes = 48;
  int box_size = 7;  // odd
};

void DeclareFrontoParallelSweepOptions(MethodOptions<FrontoParallelSweepOptions>* options) {
  options->Add("num_planes", &FrontoParallelSweepOptions::num_planes, "planes between the depth range's ends");
  options->Add("box_size", &FrontoParallelSweepOptions::box_size, "side of the box the differences are averaged over");
}

cv::Mat Grey(const cv::Mat& image) {
  cv::Mat grey, grey_float;
  if (image.channels() == 3)
    cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  else
    grey = image;
  grey.convertTo(grey_float, CV_32F);
  return grey_float;
}

class FrontoParallelSweep : public DepthMethod {
 public:
  explicit FrontoParallelSweep(const FrontoParallelSweepOptions& options) : options_(options) {}
  DepthEstimate Estimate(const InputView& reference, const std::vector<InputView>& sources, double depth_min,
                         double depth_max) const override {
    const cv::Mat reference_grey = Grey(reference.image);
    const cv::Size size = reference_grey.size();
    cv::Mat best_cost(size, CV_32F, cv::Scalar(std::numeric_limits<float>::max()));
    cv::Mat best_depth(size, CV_32F, cv::Scalar(0));
    const int num_planes = options_.num_planes;
    for (int k = 0; k < num_planes; ++k) {
      // Planes evenly in inverse depth, as the plane sweep's.
      const double inverse = 1.0 / depth_max + (1.0 / depth_min - 1.0 / depth_max) * k / (num_planes - 1);
      const double depth = 1.0 / inverse;
      cv::Mat cost(size, CV_32F, cv::Scalar(0));
      for (const InputView& source : sources) {
        // x_source ~ K_s (R + t n^T / d) K_r^-1 x_reference for the plane z = d of the reference camera.
        const Eigen::Matrix3d rotation = source.R * reference.R.transpose();
        const Eigen::Vector3d translation = source.t - rotation * reference.t;
        const Eigen::Matrix3d plane = rotation + translation * Eigen::Vector3d(0, 0, 1).transpose() / depth;
        const Eigen::Matrix3d homography = source.K * plane * reference.K.inverse();
        cv::Mat h(3, 3, CV_64F);
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c) h.at<double>(r, c) = homography(r, c);
        cv::Mat warped, difference;
        cv::warpPerspective(Grey(source.image), warped, h, size, cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                            cv::BORDER_CONSTANT, cv::Scalar(-1000));
        cv::absdiff(reference_grey, warped, difference);
        cost += cv::min(difference, 64.0);  // truncated: an occluded or unseen pixel costs at most this
      }
      cv::blur(cost, cost, cv::Size(options_.box_size, options_.box_size));
      const cv::Mat better = cost < best_cost;
      cost.copyTo(best_cost, better);
      best_depth.setTo(depth, better);
    }
    DepthEstimate estimate;
    estimate.width = size.width;
    estimate.height = size.height;
    estimate.depth.assign(best_depth.begin<float>(), best_depth.end<float>());
    estimate.coarse_confidence.assign(estimate.depth.size(), 1.0f);
    estimate.flow_confidence = estimate.coarse_confidence;
    return estimate;
  }
  std::string Description() const override {
    return "Method: fronto-parallel sweep of grey levels (a test method), " + std::to_string(options_.num_planes) +
           " planes, " + std::to_string(options_.box_size) + "x" + std::to_string(options_.box_size) + " boxes";
  }

 private:
  FrontoParallelSweepOptions options_;
};

std::unique_ptr<DepthMethod> CreateFrontoParallelSweep(const DepthMethodOptions& options) {
  const FrontoParallelSweepOptions& own = options.Get<FrontoParallelSweepOptions>();
  if (own.num_planes < 2) throw std::invalid_argument("--FrontoParallelSweep.num_planes must be at least 2");
  if (own.box_size < 1 || own.box_size % 2 == 0)
    throw std::invalid_argument("--FrontoParallelSweep.box_size must be odd and positive");
  return std::make_unique<FrontoParallelSweep>(own);
}

}  // namespace

MVS_REGISTER_DEPTH_METHOD("fronto_parallel_sweep", CreateFrontoParallelSweep);
MVS_REGISTER_METHOD_OPTIONS(FrontoParallelSweepOptions, "fronto_parallel_sweep", "FrontoParallelSweep",
                            DeclareFrontoParallelSweepOptions);

}  // namespace mvs
