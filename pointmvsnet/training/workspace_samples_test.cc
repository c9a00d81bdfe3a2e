// SPDX-License-Identifier: BSD-3-Clause
// A dense workspace as trainer samples: the views, sources and depth ranges patch_match_stereo plans, with no label
// or with the geometric maps as labels (at the image's size), and clear errors where there is nothing to sample.
#include "pointmvsnet/training/workspace_samples.h"

#include "colmap_plugin/formats/mat_file.h"
#include "colmap_plugin/formats/testing/temp_dir.h"
#include "fusion_bridge/testing/plane_scene.h"

#include <gtest/gtest.h>

#include <filesystem>

namespace mvs {
namespace {

testing::PlaneSceneOptions Scene() {
  testing::PlaneSceneOptions scene;
  scene.num_views = 4;
  return scene;
}

TEST(WorkspaceSamples, UnlabelledSamplesAreTheViewsAsStereoPlansThem) {
  TempDir dir;
  testing::WritePlaneWorkspace(dir.path(), Scene());
  WorkspaceSampleOptions options;
  options.plan.max_sources = 2;
  const WorkspaceSamples samples(dir.path(), options);
  ASSERT_EQ(samples.size(), 4u);
  const Workspace workspace(dir.path());
  const std::vector<PatchMatchEntry> entries = workspace.ReadPatchMatchEntries();
  for (size_t i = 0; i < samples.size(); ++i) {
    const StereoViewPlan expected = PlanStereoView(workspace, entries[i], options.plan);
    EXPECT_EQ(samples.name(i), entries[i].reference);
    const TrainingSample sample = samples.Load(i);
    EXPECT_TRUE(sample.depth.empty());
    ASSERT_EQ(sample.sources.size(), 2u);
    EXPECT_EQ(sample.sources.size(), expected.sources.size());
    EXPECT_DOUBLE_EQ(sample.depth_min, expected.range.min);
    EXPECT_DOUBLE_EQ(sample.depth_max, expected.range.max);
    const View& view = workspace.view(expected.view_index);
    EXPECT_EQ(sample.reference.image.cols, view.width);
    EXPECT_TRUE(sample.reference.K.isApprox(view.K));
    EXPECT_TRUE(sample.sources[0].R.isApprox(workspace.view(expected.sources[0].view_index).R));
  }
  EXPECT_EQ(samples.Spread(2), (std::vector<size_t>{1, 3}));
  EXPECT_EQ(samples.Spread(0).size(), 4u);
  EXPECT_EQ(samples.Spread(9).size(), 4u);
}

TEST(WorkspaceSamples, GeometricLabelsAreTheFiltersDepthsAtTheImageSize) {
  TempDir dir;
  const testing::PlaneSceneOptions scene = Scene();
  testing::WritePlaneWorkspace(dir.path(), scene);
  WorkspaceSampleOptions options;
  options.labels = WorkspaceLabels::kGeometric;
  const std::string error = ErrorOf([&] { WorkspaceSamples(dir.path(), options); });
  EXPECT_NE(error.find(dir.path()), std::string::npos) << error;
  EXPECT_NE(error.find("run patch_match_stereo first"), std::string::npos) << error;

  // One view with a half-size geometric map (depth 7 on its left half), one with too few depths.
  const Workspace workspace(dir.path());
  MatFile half(scene.width / 2, scene.height / 2, 1);
  for (int r = 0; r < half.height(); ++r)
    for (int c = 0; c < half.width() / 2; ++c) half.at(r, c) = 7.0f;
  WriteMatFile(workspace.DepthMapPath("view_1.png", "geometric"), half);
  MatFile sparse(scene.width, scene.height, 1);
  sparse.at(0, 0) = 3.0f;
  WriteMatFile(workspace.DepthMapPath("view_2.png", "geometric"), sparse);
  const WorkspaceSamples samples(dir.path(), options);
  ASSERT_EQ(samples.size(), 1u);
  EXPECT_EQ(samples.name(0), "view_1.png");
  const TrainingSample sample = samples.Load(0);
  ASSERT_EQ(sample.depth.cols, scene.width);
  ASSERT_EQ(sample.depth.rows, scene.height);
  EXPECT_FLOAT_EQ(sample.depth.at<float>(5, scene.width / 2 - 1), 7.0f);
  EXPECT_FLOAT_EQ(sample.depth.at<float>(5, scene.width / 2), 0.0f);
  EXPECT_EQ(cv::countNonZero(sample.depth), scene.width * scene.height / 2);

  // A damaged label map is named.
  WriteFileBytes(workspace.DepthMapPath("view_1.png", "geometric"), "1&2&1&garbage");
  const std::string damaged = ErrorOf([&] { WorkspaceSamples(dir.path(), options); });
  EXPECT_NE(damaged.find("view_1.png.geometric.bin"), std::string::npos) << damaged;
}

TEST(WorkspaceSamples, MissingImagesAreNamedOrLeftOut) {
  TempDir dir;
  testing::WritePlaneWorkspace(dir.path(), Scene());
  std::filesystem::remove(dir.path() + "/images/view_0.png");
  WorkspaceSampleOptions options;  // every other view takes view_0 as a source, so without it none is left
  const std::string error = ErrorOf([&] { WorkspaceSamples(dir.path(), options); });
  EXPECT_NE(error.find("no view to sample"), std::string::npos) << error;
  options.plan.allow_missing_files = true;  // the next best source takes its place
  const WorkspaceSamples lenient(dir.path(), options);
  EXPECT_EQ(lenient.size(), 3u);
  for (size_t i = 0; i < lenient.size(); ++i) {
    EXPECT_NE(lenient.name(i), "view_0.png");
    const TrainingSample sample = lenient.Load(i);
    EXPECT_FALSE(sample.sources.empty());
  }
}

}  // namespace
}  // namespace mvs
