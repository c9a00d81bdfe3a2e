// SPDX-License-Identifier: BSD-3-Clause
#include "view_selection/depth_range.h"

#include "colmap_plugin/formats/testing/temp_dir.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

namespace mvs {
namespace {

TEST(DepthRangeFromDepths, FollowsThePercentileRule) {
  // Depths 1..100 shuffled: sorted index floor(100 * 0.01) = 1 -> 2, floor(100 * 0.99) = 99 -> 100.
  std::vector<double> depths;
  for (int i = 1; i <= 100; ++i) depths.push_back(i);
  std::shuffle(depths.begin(), depths.end(), std::mt19937(3));
  depths.push_back(-4.0);  // behind the camera: ignored
  depths.push_back(0.0);
  const DepthRange range = DepthRangeFromDepths(depths, "v.png");
  EXPECT_DOUBLE_EQ(range.min, 2.0 * 0.75);
  EXPECT_DOUBLE_EQ(range.max, 100.0 * 1.25);
  EXPECT_EQ(range.num_points, 100);

  // 250 depths: indices 2 and 247.
  std::vector<double> more;
  for (int i = 0; i < 250; ++i) more.push_back(10.0 + i);
  const DepthRange range2 = DepthRangeFromDepths(more, "v.png");
  EXPECT_DOUBLE_EQ(range2.min, 12.0 * 0.75);
  EXPECT_DOUBLE_EQ(range2.max, 257.0 * 1.25);
}

TEST(DepthRangeFromDepths, TooFewPointsNamesTheImageAndTheCount) {
  try {
    DepthRangeFromDepths({1.0, 2.0, -3.0}, "dir/img_007.jpg");
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("dir/img_007.jpg"), std::string::npos) << message;
    EXPECT_NE(message.find("only 2 sparse point"), std::string::npos) << message;
    EXPECT_NE(message.find("depth_min"), std::string::npos) << message;
  }
}

TEST(DepthRangeOptions, RejectsBadOverrides) {
  DepthRangeOptions options;
  options.depth_min = 5;
  options.depth_max = 2;
  EXPECT_THROW(options.Check(), std::runtime_error);
  options.depth_max = -1;
  EXPECT_NO_THROW(options.Check());
  options.depth_min = 0;
  EXPECT_THROW(options.Check(), std::runtime_error);
}

TEST(ComputeDepthRange, UsesTheViewsPoseAndOverrides) {
  TempDir dir;
  SparseModel model;
  const Camera camera = Camera::Pinhole(1, 64, 48, 50, 50, 32, 24);
  model.cameras[1] = camera;
  // The camera sits at z = -10 looking down +z (t = (0, 0, 10)): depth = z + 10.
  Image seeing;
  seeing.image_id = 1;
  seeing.camera_id = 1;
  seeing.name = "seeing.png";
  seeing.SetPose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, 10));
  Image blind = seeing;
  blind.image_id = 2;
  blind.name = "blind.png";
  model.images[1] = seeing;
  model.images[2] = blind;
  for (uint64_t id = 1; id <= 200; ++id) {
    Point3D point;
    point.point3D_id = id;
    point.xyz = Eigen::Vector3d(0.01 * id, 0.0, static_cast<double>(id) - 10.0);  // depth = id
    std::vector<uint32_t> viewers = {1};
    if (id <= 3) viewers.push_back(2);
    for (const uint32_t image_id : viewers) {
      Image& image = model.images.at(image_id);
      point.track.push_back({image_id, static_cast<uint32_t>(image.points2D.size())});
      image.points2D.emplace_back(1.0, 1.0);
      image.point3D_ids.push_back(static_cast<int64_t>(id));
    }
    model.points3D[id] = point;
  }
  WriteSparseModelBinary(model, dir / "sparse");
  const Workspace workspace(dir.path(), /*check_images=*/false);

  const View& view = workspace.view(workspace.ViewIndex("seeing.png"));
  const DepthRange range = ComputeDepthRange(view, workspace.model());
  EXPECT_NEAR(range.min, 3.0 * 0.75, 1e-9);    // sorted depths 1..200, index 2
  EXPECT_NEAR(range.max, 199.0 * 1.25, 1e-9);  // index 198
  EXPECT_EQ(range.num_points, 200);

  DepthRangeOptions overrides;
  overrides.depth_max = 500;
  const DepthRange half = ComputeDepthRange(view, workspace.model(), overrides);
  EXPECT_NEAR(half.min, 3.0 * 0.75, 1e-9);
  EXPECT_DOUBLE_EQ(half.max, 500.0);

  // blind.png sees 3 points: an error that names it, unless both bounds are given.
  EXPECT_THROW(ComputeDepthRanges(workspace), std::runtime_error);
  try {
    ComputeDepthRange(workspace.view(workspace.ViewIndex("blind.png")), workspace.model());
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("blind.png sees only 3"), std::string::npos) << e.what();
  }
  overrides.depth_min = 1.0;
  const std::vector<DepthRange> given = ComputeDepthRanges(workspace, overrides);
  ASSERT_EQ(given.size(), 2u);
  EXPECT_DOUBLE_EQ(given[1].min, 1.0);
  EXPECT_DOUBLE_EQ(given[1].max, 500.0);
  EXPECT_EQ(given[0].num_view_points, 200);
  EXPECT_EQ(given[0].num_points_inside, 200);
  // A range far from the scene holds none of the view's points: the runner warns with their depths.
  overrides.depth_min = 1000;
  overrides.depth_max = 20000;
  const DepthRange far = ComputeDepthRange(view, workspace.model(), overrides);
  EXPECT_EQ(far.num_view_points, 200);
  EXPECT_EQ(far.num_points_inside, 0);
  EXPECT_DOUBLE_EQ(far.view_points_min, 1.0);
  EXPECT_DOUBLE_EQ(far.view_points_max, 200.0);
  EXPECT_EQ(range.num_view_points, 0);  // from the model alone: not counted
}

}  // namespace
}  // namespace mvs
