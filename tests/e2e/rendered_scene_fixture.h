// SPDX-License-Identifier: BSD-3-Clause
// The suite fixture of the end-to-end tests: one rendered 20-view scene taken through COLMAP's own SfM
// (scripts/sparse_from_known_poses.sh) once per test binary, and the steps the tests share.
#pragma once

#include "colmap_plugin/formats/ply.h"
#include "colmap_plugin/formats/testing/temp_dir.h"
#include "evaluation/cloud_metrics.h"
#include "fusion_bridge/colmap_fusion.h"
#include "fusion_bridge/geometric_filter.h"
#include "tests/e2e/e2e_support.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>
#include <random>

namespace mvs {

class RenderedSceneE2E : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = new TempDir();
    scene_ = new E2EScene(MakeE2EScene(root_->path(), "object_ring", /*seed=*/11, /*num_views=*/20, 320, 240));
    std::cout << scene_->sfm_log << std::endl;
  }
  static void TearDownTestSuite() {
    delete scene_;
    delete root_;
  }

  // Writes every view's ground truth as stereo/depth_maps/<name>.photometric.bin, perturbed by `perturb`.
  // Returns the outlier mask of each view (true where perturb made an outlier).
  static std::vector<std::vector<bool>> WriteDepthMaps(const Workspace& workspace, double noise, double outliers,
                                                       uint64_t seed) {
    std::mt19937_64 random(seed);
    std::normal_distribution<double> gaussian(0.0, noise);
    std::uniform_real_distribution<double> uniform(0.0, 1.0);
    std::vector<std::vector<bool>> outlier_masks;
    for (const View& view : workspace.views()) {
      MatFile depth = ReadGroundTruthDepth(workspace, view.name);
      float lo = 1e30f, hi = 0;
      for (float d : depth.data()) {
        if (d > 0) lo = std::min(lo, d), hi = std::max(hi, d);
      }
      std::vector<bool> mask(depth.data().size(), false);
      for (size_t i = 0; i < depth.data().size(); ++i) {
        float& d = depth.data()[i];
        if (d <= 0) continue;
        if (noise > 0) d = static_cast<float>(d * (1.0 + gaussian(random)));
        if (outliers > 0 && uniform(random) < outliers) {
          d = static_cast<float>(lo + (hi - lo) * uniform(random));
          mask[i] = true;
        }
      }
      WriteMatFile(workspace.DepthMapPath(view.name, "photometric"), depth);
      outlier_masks.push_back(std::move(mask));
    }
    return outlier_masks;
  }

  static CloudMetrics Fuse(const Workspace& workspace, const std::string& output, double threshold) {
    WriteWorkspaceFusionConfig(workspace, "geometric");
    StereoFusionOptions fusion;
    fusion.workspace_path = workspace.path();
    fusion.output_path = output;
    fusion.input_type = "geometric";
    const StereoFusionResult result = RunColmapStereoFusion(fusion);
    std::cout << "stereo_fusion: " << result.num_points << " points in " << result.seconds << " s" << std::endl;
    return Score(workspace, output, threshold);
  }

  // Accuracy against the exact mesh; completeness against the surface the cameras see.
  static CloudMetrics Score(const Workspace& workspace, const std::string& output, double threshold) {
    const PlyData fused = ReadPly(output);
    const PlyData mesh = ReadPly(workspace.path() + "/gt/mesh.ply");
    const CloudMetrics against_mesh = EvaluatePointCloudAgainstMesh(fused.vertices, mesh, threshold);
    const CloudMetrics against_visible =
        EvaluatePointCloud(fused.vertices, GroundTruthVisibleCloud(workspace, 2), threshold);
    CloudMetrics metrics = against_mesh;
    metrics.recall = against_visible.recall;
    metrics.completeness_mean = against_visible.completeness_mean;
    metrics.completeness_median = against_visible.completeness_median;
    metrics.num_gt_points = against_visible.num_gt_points;
    metrics.fscore = metrics.precision + metrics.recall > 0
                         ? 2 * metrics.precision * metrics.recall / (metrics.precision + metrics.recall)
                         : 0;
    return metrics;
  }

  static void Print(const std::string& label, const CloudMetrics& m, double extent) {
    std::cout << label << ": " << m.num_points << " points, accuracy median " << m.accuracy_median << " ("
              << 100 * m.accuracy_median / extent << " % of extent " << extent << "), mean " << m.accuracy_mean
              << "; completeness (recall) at " << m.threshold << ": " << 100 * m.recall << " %, precision "
              << 100 * m.precision << " %, F " << 100 * m.fscore << " %" << std::endl;
  }

  static inline TempDir* root_ = nullptr;
  static inline E2EScene* scene_ = nullptr;
};

}  // namespace mvs
