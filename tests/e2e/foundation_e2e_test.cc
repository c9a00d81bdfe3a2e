// SPDX-License-Identifier: BSD-3-Clause
// The foundation end to end, with ground truth: a rendered 20-view scene, sparse points from COLMAP's own
// SfM (CPU SIFT, exhaustive matching, point_triangulator on the known poses, image_undistorter), the
// ground-truth depth written through our matrix writer, our normals and geometric filter, COLMAP's
// stereo_fusion, and our evaluator.
#include "colmap_plugin/formats/ply.h"
#include "colmap_plugin/formats/testing/temp_dir.h"
#include "evaluation/cloud_metrics.h"
#include "fusion_bridge/colmap_fusion.h"
#include "fusion_bridge/geometric_filter.h"
#include "tests/e2e/rendered_scene_fixture.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <iostream>
#include <memory>
#include <random>

namespace mvs {
namespace {

namespace fs = std::filesystem;

TEST_F(RenderedSceneE2E, SfmFromColmapGivesSparsePointsOnTheSurface) {
  const Workspace workspace(scene_->workspace_path);
  ASSERT_EQ(workspace.views().size(), 20u);
  EXPECT_GT(workspace.model().points3D.size(), 500u);
  // Sparse points agree with the ground-truth depth where they project (validates both conventions).
  std::vector<double> errors;
  for (const View& view : workspace.views()) {
    const MatFile depth = ReadGroundTruthDepth(workspace, view.name);
    for (uint64_t id : view.point3D_ids) {
      const Eigen::Vector3d x = view.R * workspace.model().points3D.at(id).xyz + view.t;
      const Eigen::Vector3d p = view.K * x;
      const int c = static_cast<int>(std::lround(p.x() / p.z())), r = static_cast<int>(std::lround(p.y() / p.z()));
      if (c < 0 || r < 0 || c >= depth.width() || r >= depth.height() || depth.at(r, c) <= 0) continue;
      errors.push_back(std::abs(x.z() - depth.at(r, c)) / depth.at(r, c));
    }
  }
  ASSERT_GT(errors.size(), 1500u);
  std::nth_element(errors.begin(), errors.begin() + errors.size() / 2, errors.end());
  std::cout << "sparse point depth vs ground truth: median relative error " << errors[errors.size() / 2] << " over "
            << errors.size() << " observations" << std::endl;
  EXPECT_LT(errors[errors.size() / 2], 0.005);
}

TEST_F(RenderedSceneE2E, GroundTruthDepthFusesAccurately) {
  const Workspace workspace(scene_->workspace_path);
  WriteDepthMaps(workspace, 0.0, 0.0, 1);
  GeometricFilterOptions filter;
  filter.verbose = false;
  const GeometricFilterResult filtered = GeometricFilter(workspace, filter);
  size_t input = 0, kept = 0;
  for (const auto& view : filtered.views) input += view.num_input, kept += view.num_kept;
  std::cout << "exact depth: geometric filter kept " << kept << " of " << input << std::endl;
  EXPECT_GT(static_cast<double>(kept) / input, 0.8);

  const double threshold = 0.005 * scene_->extent;
  const CloudMetrics metrics = Fuse(workspace, root_->path() + "/fused_exact.ply", threshold);
  Print("exact depth", metrics, scene_->extent);
  EXPECT_LT(metrics.accuracy_median, 0.001 * scene_->extent);
  EXPECT_GT(metrics.recall, 0.90);
}

TEST_F(RenderedSceneE2E, GeometricFilterRemovesOutliersFromNoisyDepth) {
  const Workspace workspace(scene_->workspace_path);
  const auto outlier_masks = WriteDepthMaps(workspace, 0.02, 0.10, 2);
  GeometricFilterOptions filter;
  filter.verbose = false;
  filter.consistency.max_relative_depth_error = 0.05;  // 2 % noise on both sides of the comparison
  filter.consistency.max_reprojection_error = 2.0;
  filter.recompute_normals = true;  // from the noisy depth, not the previous test's exact maps
  GeometricFilter(workspace, filter);
  size_t outliers_before = 0, outliers_after = 0, inliers_before = 0, inliers_after = 0;
  for (size_t v = 0; v < workspace.views().size(); ++v) {
    const View& view = workspace.view(v);
    const MatFile before = ReadMatFile(workspace.DepthMapPath(view.name, "photometric"), 1);
    const MatFile after = ReadMatFile(workspace.DepthMapPath(view.name, "geometric"), 1);
    for (size_t i = 0; i < before.data().size(); ++i) {
      if (before.data()[i] <= 0) continue;
      const bool outlier = outlier_masks[v][i];
      (outlier ? outliers_before : inliers_before) += 1;
      if (after.data()[i] > 0) (outlier ? outliers_after : inliers_after) += 1;
    }
  }
  std::cout << "noisy depth: outliers " << outliers_before << " -> " << outliers_after << " ("
            << 100.0 * outliers_after / outliers_before << " % left), inliers " << inliers_before << " -> "
            << inliers_after << " (" << 100.0 * inliers_after / inliers_before << " % kept)" << std::endl;
  EXPECT_LT(static_cast<double>(outliers_after) / outliers_before, 0.10);
  EXPECT_GT(static_cast<double>(inliers_after) / inliers_before, 0.4);

  const double threshold = 0.005 * scene_->extent;
  const CloudMetrics metrics = Fuse(workspace, root_->path() + "/fused_noisy.ply", threshold);
  Print("noisy depth", metrics, scene_->extent);
  // Fusion averages the surviving noisy depths: a few times worse than exact depth, still on the surface.
  EXPECT_LT(metrics.accuracy_median, 0.005 * scene_->extent);
  EXPECT_GT(metrics.recall, 0.5);
}

}  // namespace
}  // namespace mvs
