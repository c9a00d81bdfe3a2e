// SPDX-License-Identifier: BSD-3-Clause
#include "pointmvsnet/training/workspace_samples.h"

#include "colmap_plugin/formats/mat_file.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <filesystem>
#include <stdexcept>

namespace mvs {

InputView ReadWorkspaceView(const View& view) {
  InputView input;
  input.image = cv::imread(view.image_path, cv::IMREAD_COLOR);
  if (input.image.empty()) throw std::runtime_error(view.image_path + ": cannot read the image");
  if (input.image.cols != view.width || input.image.rows != view.height) {
    throw std::runtime_error(view.image_path + ": image is " + std::to_string(input.image.cols) + "x" +
                             std::to_string(input.image.rows) + " but its camera is " + std::to_string(view.width) +
                             "x" + std::to_string(view.height));
  }
  static_cast<PinholeCamera&>(input) = view;
  return input;
}

namespace {

// The geometric map of `view` at the image's size: map pixel (c, r) covers image pixels [c W / w, (c + 1) W / w).
cv::Mat ReadLabel(const Workspace& workspace, const View& view) {
  const std::string path = workspace.DepthMapPath(view.name, "geometric");
  const MatFile map = ReadMatFile(path, 1);
  cv::Mat label(map.height(), map.width(), CV_32F);
  for (int r = 0; r < map.height(); ++r)
    for (int c = 0; c < map.width(); ++c) {
      const float d = map.at(r, c);
      label.at<float>(r, c) = std::isfinite(d) && d > 0 ? d : 0.0f;
    }
  if (label.cols != view.width || label.rows != view.height) {
    label = ResizeNearestMap(label, cv::Size(view.width, view.height));
  }
  return label;
}

}  // namespace

void WorkspaceSampleOptions::Check() const {
  if (plan.max_sources < 1) throw std::invalid_argument("WorkspaceSampleOptions: plan.max_sources must be >= 1");
  plan.depth_range.Check();
  if (!(min_label_fraction >= 0 && min_label_fraction < 1))
    throw std::invalid_argument("WorkspaceSampleOptions: min_label_fraction must be in [0, 1)");
}

WorkspaceSamples::WorkspaceSamples(const std::string& workspace_path, const WorkspaceSampleOptions& options)
    : workspace_(workspace_path, /*check_images=*/false), options_(options) {
  options.Check();
  size_t without_labels = 0;
  for (const PatchMatchEntry& entry : workspace_.ReadPatchMatchEntries()) {
    StereoViewPlan plan = PlanStereoView(workspace_, entry, options.plan);
    if (!plan.problem.empty()) continue;
    if (options.labels == WorkspaceLabels::kGeometric) {
      const View& view = workspace_.view(plan.view_index);
      const std::string path = workspace_.DepthMapPath(view.name, "geometric");
      if (!std::filesystem::exists(path)) {
        ++without_labels;
        continue;
      }
      const cv::Mat label = ReadLabel(workspace_, view);  // a damaged map throws, naming the file
      if (cv::countNonZero(label) < options.min_label_fraction * label.total()) {
        ++without_labels;
        continue;
      }
    }
    names_.push_back(entry.reference);
    views_.push_back(std::move(plan));
  }
  if (views_.empty()) {
    throw std::runtime_error(workspace_.path() + ": no view to sample (" +
                             (without_labels > 0 ? std::to_string(without_labels) +
                                                       " views lack geometric depth maps with enough depths; run "
                                                       "patch_match_stereo first"
                                                 : std::string("no view of patch-match.cfg has sources, a depth "
                                                               "range and its images")) +
                             ")");
  }
}

const std::string& WorkspaceSamples::name(size_t i) const { return names_.at(i); }
const StereoViewPlan& WorkspaceSamples::plan(size_t i) const { return views_.at(i); }

TrainingSample WorkspaceSamples::Load(size_t i) const {
  const StereoViewPlan& plan = views_.at(i);
  const View& view = workspace_.view(plan.view_index);
  TrainingSample sample;
  sample.reference = ReadWorkspaceView(view);
  for (const ScoredView& source : plan.sources)
    sample.sources.push_back(ReadWorkspaceView(workspace_.view(source.view_index)));
  sample.depth_min = plan.range.min;
  sample.depth_max = plan.range.max;
  if (options_.labels == WorkspaceLabels::kGeometric) sample.depth = ReadLabel(workspace_, view);
  return sample;
}

std::vector<size_t> WorkspaceSamples::Spread(int count) const {
  std::vector<size_t> indices;
  const size_t n = views_.size();
  if (count <= 0 || static_cast<size_t>(count) >= n) {
    for (size_t i = 0; i < n; ++i) indices.push_back(i);
    return indices;
  }
  // The centres of `count` equal parts of the list.
  for (int k = 0; k < count; ++k) indices.push_back(static_cast<size_t>((2 * k + 1) * n / (2 * count)));
  return indices;
}

}  // namespace mvs
