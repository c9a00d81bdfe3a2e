// SPDX-License-Identifier: BSD-3-Clause
#include "pointmvsnet/methods/plane_sweep_method.h"

#include "pointmvsnet/methods/depth_method.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <string>

namespace mvs {

InputView ViewAtSize(const InputView& view, const cv::Size& size) {
  InputView out;
  if (size == view.image.size())
    out.image = view.image;
  else
    cv::resize(view.image, out.image, size, 0, 0, cv::INTER_AREA);
  out.width = size.width;
  out.height = size.height;
  out.K = ScaleIntrinsics(view.K, view.image.cols, view.image.rows, size.width, size.height);
  out.R = view.R;
  out.t = view.t;
  return out;
}

std::vector<InputView> SourcesAtReferenceScale(const InputView& reference, const std::vector<InputView>& sources,
                                               const cv::Size& reference_size) {
  const double scale = static_cast<double>(reference_size.width) / reference.image.cols;
  std::vector<InputView> scaled;
  for (const InputView& source : sources) {
    scaled.push_back(ViewAtSize(source, cv::Size(std::max(8, static_cast<int>(source.image.cols * scale)),
                                                 std::max(8, static_cast<int>(source.image.rows * scale)))));
  }
  return scaled;
}

std::string PlaneSweepDescription(const PlaneSweepOptions& options) {
  return "plane-sweep NCC stereo (" + std::to_string(options.num_planes) + " planes, " + options.WindowDescription() +
         (options.semi_global
              ? ", semi-global aggregation over " + std::to_string(options.semi_global_options.num_paths) + " paths"
              : std::string()) +
         ")";
}

DepthEstimate EstimateByPlaneSweep(const InputView& reference, const std::vector<InputView>& sources, double depth_min,
                                   double depth_max, const PlaneSweepOptions& options, int max_image_size) {
  const cv::Size size = NetworkImageSize(reference.image.cols, reference.image.rows, max_image_size);
  return EstimateByPlaneSweepWindows(reference, sources, depth_min, depth_max, options, {options.WindowRadiusFor(size)},
                                     max_image_size)
      .front();
}

std::vector<DepthEstimate> EstimateByPlaneSweepWindows(const InputView& reference,
                                                       const std::vector<InputView>& sources, double depth_min,
                                                       double depth_max, const PlaneSweepOptions& options,
                                                       const std::vector<int>& window_radii, int max_image_size) {
  const auto start = std::chrono::steady_clock::now();
  const cv::Size size = NetworkImageSize(reference.image.cols, reference.image.rows, max_image_size);
  const std::vector<PlaneSweepResult> results =
      PlaneSweepStereoWindows(ViewAtSize(reference, size), SourcesAtReferenceScale(reference, sources, size), depth_min,
                              depth_max, options, window_radii);
  std::vector<DepthEstimate> estimates;
  for (const PlaneSweepResult& result : results) {
    DepthEstimate& estimate = estimates.emplace_back();
    estimate.width = size.width;
    estimate.height = size.height;
    estimate.depth.assign(result.depth.begin<float>(), result.depth.end<float>());
    estimate.coarse_confidence.assign(result.confidence.begin<float>(), result.confidence.end<float>());
    estimate.flow_confidence = estimate.coarse_confidence;
  }
  StageReport stage;
  stage.name = window_radii.size() == 1 ? "plane_sweep" : "plane_sweep x" + std::to_string(window_radii.size());
  stage.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  estimates.front().stages.push_back(stage);
  estimates.front().seconds = stage.seconds;
  return estimates;
}

namespace {

class PlaneSweepMethod : public DepthMethod {
 public:
  explicit PlaneSweepMethod(const PlaneSweepMethodOptions& options)
      : sweep_(options.sweep), max_image_size_(options.max_image_size), working_(options.working) {
    sweep_.Check();
  }
  DepthEstimate Estimate(const InputView& reference, const std::vector<InputView>& sources, double depth_min,
                         double depth_max) const override {
    return EstimateByPlaneSweep(
        reference, sources, depth_min, depth_max, sweep_,
        working_.StageMaxImageSize(reference.image.cols, reference.image.rows, max_image_size_));
  }
  std::string Description() const override { return "Method: " + PlaneSweepDescription(sweep_); }

 private:
  PlaneSweepOptions sweep_;
  int max_image_size_;
  WorkingResolution working_;
};

std::unique_ptr<DepthMethod> CreatePlaneSweep(const DepthMethodOptions& options) {
  return std::make_unique<PlaneSweepMethod>(options.Get<PlaneSweepMethodOptions>());
}

}  // namespace

MVS_REGISTER_DEPTH_METHOD("plane_sweep", CreatePlaneSweep,
                          DepthMethodTraits{/*learned=*/false, /*sweeps_planes=*/true});

}  // namespace mvs
