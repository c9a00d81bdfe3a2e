// SPDX-License-Identifier: BSD-3-Clause
// The views of a COLMAP dense workspace as samples of the trainer, with the sources and depth range that
// patch_match_stereo plans for them (view_selection/stereo_view_plan.h): the label-free real images that adapt the
// network to a user's own photographs. Without labels they feed the batch-norm statistics pass
// (Trainer::UpdateStatistics); with the workspace's geometric depth maps as labels (the depths its sources confirmed)
// they are self-training samples on real images, where the loss counts only the confirmed pixels.
#pragma once

#include "colmap_plugin/formats/workspace.h"
#include "pointmvsnet/training/trainer.h"
#include "view_selection/stereo_view_plan.h"

#include <string>
#include <vector>

namespace mvs {

// The view's image as cv::imread reads it (BGR), with its camera; throws naming the file when it cannot be read or
// its size is not its camera's.
InputView ReadWorkspaceView(const View& view);

enum class WorkspaceLabels {
  kNone,       // unlabelled samples (TrainingSample::depth empty)
  kGeometric,  // stereo/depth_maps/<name>.geometric.bin, 0 where the filter removed the depth
};

struct WorkspaceSampleOptions {
  StereoViewPlanOptions plan;  // as patch_match_stereo plans its views (--PointMVSNet.num_source_views, depth range)
  WorkspaceLabels labels = WorkspaceLabels::kNone;
  // With geometric labels, views whose map has fewer than this share of valid pixels are left out.
  double min_label_fraction = 0.05;

  void Check() const;  // throws std::invalid_argument naming the field
};

class WorkspaceSamples {
 public:
  // Plans every view of the workspace's patch-match.cfg; keeps those stereo can compute (and, with geometric
  // labels, whose geometric map reads back and has enough depths). Throws naming the workspace when none is left.
  WorkspaceSamples(const std::string& workspace_path, const WorkspaceSampleOptions& options);

  size_t size() const { return views_.size(); }
  const std::string& name(size_t i) const;  // image name of sample i, in patch-match.cfg order
  const StereoViewPlan& plan(size_t i) const;
  // Sample i: reference and sources read at their full size (the trainer scales them as inference does), the
  // planned depth range and, with labels, the label map at the reference image's size (nearest). Throws naming
  // the file when an image or a label map cannot be read.
  TrainingSample Load(size_t i) const;
  // `count` sample indices spread evenly over the views (all of them when count <= 0 or >= size()).
  std::vector<size_t> Spread(int count) const;

 private:
  Workspace workspace_;
  WorkspaceSampleOptions options_;
  std::vector<std::string> names_;
  std::vector<StereoViewPlan> views_;
};

}  // namespace mvs
