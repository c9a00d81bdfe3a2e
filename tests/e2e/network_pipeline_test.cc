// SPDX-License-Identifier: BSD-3-Clause
// The product end to end, as a user runs it: the rendered scene's COLMAP workspace (the fixture's SfM),
// `colmap_pointmvsnet patch_match_stereo` with the shipped weights, then COLMAP's own unchanged
// `colmap stereo_fusion`, scored against the ground truth.
#include "tests/e2e/rendered_scene_fixture.h"

#include "evaluation/depth_metrics.h"

#include <filesystem>

namespace mvs {
namespace {

namespace fs = std::filesystem;

const std::string kBinary = PluginBinary();
const std::string kShippedWeights = std::string(MVS_SOURCE_ROOT) + "/weights/point_mvsnet.weights";

TEST_F(RenderedSceneE2E, ShippedNetworkThroughColmapFusion) {
  ASSERT_TRUE(fs::exists(kShippedWeights)) << "the repository ships " << kShippedWeights;
  // A copy, so that the ground-truth tests' maps do not mix in.
  const std::string workspace_path = root_->path() + "/network";
  fs::create_directories(workspace_path + "/stereo");
  for (const char* part : {"images", "sparse", "gt"}) {
    fs::copy(scene_->workspace_path + "/" + part, workspace_path + "/" + part, fs::copy_options::recursive);
  }
  fs::copy_file(scene_->workspace_path + "/stereo/patch-match.cfg", workspace_path + "/stereo/patch-match.cfg");

  std::string log;
  ASSERT_EQ(RunShell(kBinary + " patch_match_stereo --workspace_path " + workspace_path, &log), 0) << log;
  EXPECT_NE(log.find("Processing view 20 / 20"), std::string::npos);
  EXPECT_NE(log.find("20 views done"), std::string::npos) << log.substr(log.size() > 2000 ? log.size() - 2000 : 0);

  const Workspace workspace(workspace_path);
  DepthErrorAccumulator photometric;
  for (const View& view : workspace.views()) {
    const MatFile depth = ReadMatFile(workspace.DepthMapPath(view.name, "photometric"), 1);
    const MatFile gt = ReadGroundTruthDepth(workspace, view.name);
    EXPECT_EQ(depth.width(), view.width);  // three iterations end at half resolution, upsampled when written
    photometric.Add(depth, gt, view.name);
  }
  const DepthMetrics depth_metrics = photometric.Metrics();
  std::cout << "network photometric depth: completeness " << 100 * depth_metrics.completeness
            << " %, median relative error " << depth_metrics.median_relative_error << ", within 1 % "
            << 100 * depth_metrics.accurate_fraction_relative[1] << " %" << std::endl;

  // The unchanged COLMAP command of a user's script.
  const std::string fused = workspace_path + "/fused.ply";
  log.clear();
  ASSERT_EQ(RunShell("colmap stereo_fusion --workspace_path " + workspace_path + " --output_path " + fused +
                         " --StereoFusion.min_num_pixels 3",
                     &log),
            0)
      << log;
  const double threshold = 0.005 * scene_->extent;
  const CloudMetrics metrics = Score(workspace, fused, threshold);
  Print("network", metrics, scene_->extent);
  // Shipped step-8216 weights measured 8497 points, median accuracy 0.047 % of the extent, precision 100 %,
  // recall 72.9 % (step 3752: 3870 points, recall 52 %). SfM is not bit-repeatable, so the bounds leave a margin.
  EXPECT_GT(metrics.num_points, 5500u);
  EXPECT_LT(metrics.accuracy_median, 0.001 * scene_->extent);
  EXPECT_GT(metrics.precision, 0.95);
  EXPECT_GT(metrics.recall, 0.60);
}

}  // namespace
}  // namespace mvs
