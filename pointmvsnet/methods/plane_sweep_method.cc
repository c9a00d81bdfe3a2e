// SPDX-License-Identifier: BSD-3-Clause
#include "pointmvsnet/methods/plane_sweep_method.h"

#include "pointmvsnet/methods/depth_method.h"
#include "pointmvsnet/methods/method_options_section.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <stdexcept>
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

void PlaneSweepMethodOptions::Check() const {
  auto require = [](bool ok, const std::string& what) {
    if (!ok) throw std::invalid_argument(what);
  };
  require(sweep.window_radius >= 1 || sweep.window_radius == -1,
          "--PlaneSweep.window_radius must be -1 (3 % of the image's side) or >= 1");
  try {  // the library's rules, with the option's name: each field is --PlaneSweep.semi_global_<field>
    sweep.semi_global_options.Check();
  } catch (const std::invalid_argument& error) {
    const std::string prefix = "SemiGlobalOptions: ";
    std::string what = error.what();
    if (what.rfind(prefix, 0) == 0) what = "--PlaneSweep.semi_global_" + what.substr(prefix.size());
    throw std::invalid_argument(what);
  }
  for (const double share : extra_window_shares) {
    require(share > 0 && share < 0.5,
            "--PlaneSweep.extra_window_shares: each share must be in (0, 0.5), got " + std::to_string(share));
  }
  working.Check("--PlaneSweep.");
  require(num_planes == -1 || num_planes >= 2, "--PlaneSweep.num_planes must be -1 or >= 2");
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

namespace {

// --PlaneSweep.*: the plane_sweep method's options, which the network's sweep candidates start from too. Its record
// is the pipeline's (the sweep's settings under plane_sweep.*, as the candidates' are).
void DeclarePlaneSweepOptions(MethodOptions<PlaneSweepMethodOptions>* options) {
  using Group = PlaneSweepMethodOptions;
  options->Caption("The plane sweep: the plane_sweep method's and the network's sweep candidates' (--PlaneSweep.*)");
  options->RecordedByTheMethod();
  options->Add(
      "window_radius", &Group::sweep, &PlaneSweepOptions::window_radius,
      "NCC window radius of the plane sweep ((2 r + 1)^2 pixels), the plane_sweep method's and the network's sweep "
      "candidate's; -1: a side of 3 % of the image's longest side (19x19 at 640 px, 9x9 at 320)");
  options->Add(
      "working_scale", &Group::working, &WorkingResolution::scale,
      "every plane sweep works at this share of the maps' longest side, its maps upsampled to the maps' size; 1: at "
      "the maps' size");
  options->Add("working_max_image_size", &Group::working, &WorkingResolution::max_image_size,
               "and at most this longest side (-1: no limit)");
  options->Add("working_min_image_size", &Group::working, &WorkingResolution::min_image_size,
               "and at least this longest side (or the maps')");
  options->Add("num_planes", &Group::num_planes,
               "planes of the plane_sweep method's sweeps (and of the network's sweep candidates where "
               "--PatchMatchStereo.sweep_candidate_num_planes is -1) over the depth range (spaced as "
               "--PlaneSweep.inverse_depth says); -1: --PointMVSNet.num_depth_planes");
  options->Add(
      "extra_window_shares", &Group::extra_window_shares_text,
      "with --PatchMatchStereo.method plane_sweep, further sweeps in the same pass with windows of these shares "
      "of the image's longest side (*.sweep_1.bin, *.sweep_2.bin, ...; 0.014,0.048: 9x9 and 31x31 at 640 px), "
      "further candidates of the geometric filter; none: one sweep");
  options->Add(
      "inverse_depth", &Group::sweep, &PlaneSweepOptions::inverse_depth,
      "the plane sweep's planes evenly spaced in 1 / depth (even steps of disparity); 0: evenly in depth, as the "
      "network's");
  options->Add(
      "semi_global", &Group::sweep, &PlaneSweepOptions::semi_global,
      "aggregate the plane sweep's costs semi-globally (along semi_global_num_paths image paths) before taking each "
      "pixel's best plane: better depth maps, no better fused clouds on the real validation (docs/quality.md)");
  options->Add("semi_global_num_paths", &Group::sweep, &PlaneSweepOptions::semi_global_options,
               &SemiGlobalOptions::num_paths,
               "paths of the semi-global aggregation: 4 (rows and columns) or 8 (also the diagonals)");
  options->Add("semi_global_small_penalty", &Group::sweep, &PlaneSweepOptions::semi_global_options,
               &SemiGlobalOptions::small_penalty,
               "its penalty, in units of (1 - NCC) / 2, where a neighbour's plane is one plane off");
  options->Add("semi_global_large_penalty", &Group::sweep, &PlaneSweepOptions::semi_global_options,
               &SemiGlobalOptions::large_penalty,
               "its penalty where a neighbour's plane is further off and the image is flat between them");
  options->Add(
      "semi_global_edge_gray_levels", &Group::sweep, &PlaneSweepOptions::semi_global_options,
      &SemiGlobalOptions::edge_gray_levels,
      "the large penalty is divided by 1 + the grey-level step between the neighbours over this (8-bit units)");
  options->Finish([](Group& g, const std::string& command) {
    g.extra_window_shares = g.extra_window_shares_text == "none" ? std::vector<double>()
                                                                 : ParseNumberList(g.extra_window_shares_text, command,
                                                                                   "--PlaneSweep.extra_window_shares");
  });
}

}  // namespace

MVS_REGISTER_METHOD_OPTIONS(PlaneSweepMethodOptions, "plane_sweep", "PlaneSweep", DeclarePlaneSweepOptions);

}  // namespace mvs
