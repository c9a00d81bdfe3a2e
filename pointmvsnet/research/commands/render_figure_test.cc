// SPDX-License-Identifier: BSD-3-Clause
// render_figure and the picture functions behind it, on the analytic plane workspace.
#include "colmap_plugin/commands/picture.h"
#include "colmap_plugin/commands/testing/run_command.h"
#include "colmap_plugin/formats/testing/temp_dir.h"
#include "fusion_bridge/testing/plane_scene.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

namespace mvs {
namespace {

TEST(Picture, DepthMapColoursNearAndFarApartAndInvalidWhite) {
  MatFile depth(4, 1, 1);
  depth.at(0, 0) = 1.0f;
  depth.at(0, 1) = 2.0f;
  depth.at(0, 2) = 0.0f;  // invalid
  depth.at(0, 3) = 1.5f;
  const cv::Mat picture = DrawDepthMap(depth, 1.0, 2.0, cv::Size(8, 2));
  ASSERT_EQ(picture.size(), cv::Size(8, 2));
  EXPECT_EQ(picture.at<cv::Vec3b>(0, 4), cv::Vec3b(255, 255, 255));
  EXPECT_NE(picture.at<cv::Vec3b>(0, 0), picture.at<cv::Vec3b>(0, 2));  // near and far differ
  const auto [low, high] = DepthDisplayRange(depth);
  EXPECT_GE(low, 1.0);
  EXPECT_LE(high, 2.0);
  EXPECT_LT(low, high);
}

TEST(Picture, ColourBarRunsNearToFarWithLabelledEnds) {
  const cv::Mat bar = DrawColourBar(0.5, 4.0, 300, "m");
  ASSERT_EQ(bar.cols, 300);
  // The strip's left end is the colour of depth_min in a depth map, its right end that of depth_max.
  MatFile ends(2, 1, 1);
  ends.at(0, 0) = 0.5f;
  ends.at(0, 1) = 4.0f;
  const cv::Mat map = DrawDepthMap(ends, 0.5, 4.0);
  EXPECT_EQ(bar.at<cv::Vec3b>(5, 40), map.at<cv::Vec3b>(0, 0));
  EXPECT_EQ(bar.at<cv::Vec3b>(5, 259), map.at<cv::Vec3b>(0, 1));
  // Labels: dark text pixels under the strip.
  cv::Mat dark;
  cv::inRange(bar(cv::Rect(0, 18, bar.cols, bar.rows - 18)), cv::Scalar(0, 0, 0), cv::Scalar(90, 90, 90), dark);
  EXPECT_GT(cv::countNonZero(dark), 30);
  EXPECT_THROW(DrawColourBar(2.0, 2.0, 300), std::invalid_argument);
}

TEST(Picture, RenderFigureDrawsCloudDepthAndImagePanels) {
  TempDir dir;
  testing::PlaneSceneOptions scene;
  scene.num_views = 2;
  scene.map_width = 80;
  scene.map_height = 60;
  testing::WritePlaneWorkspace(dir.path(), scene);
  // A cloud of the plane's depth: the first view's depth back-projected is enough for a picture.
  const Workspace workspace(dir.path(), /*check_images=*/false);
  const View& view = workspace.view(0);
  const MatFile depth = ReadMatFile(workspace.DepthMapPath(view.name, "photometric"), 1);
  PlyData cloud;
  for (int r = 0; r < depth.height(); r += 2) {
    for (int c = 0; c < depth.width(); c += 2) {
      const double sx = static_cast<double>(view.width) / depth.width();
      const Eigen::Vector3d ray = view.K.inverse() * Eigen::Vector3d((c + 0.5) * sx, (r + 0.5) * sx, 1.0);
      const Eigen::Vector3d world = view.R.transpose() * (depth.at(r, c) * ray - view.t);
      cloud.vertices.push_back(world.cast<float>());
    }
  }
  WritePly(dir / "cloud.ply", cloud);
  cv::imwrite(dir / "photo.png", cv::Mat(30, 40, CV_8UC3, cv::Scalar(10, 200, 10)));
  const std::string output = dir / "figure.png";
  ASSERT_EQ(RunCommand({"render_figure", "--workspace_path", dir.path(), "--output_path", output, "--panels",
                        "cloud=" + dir / "cloud.ply" + ";depth=" + workspace.DepthMapPath(view.name, "photometric") +
                            ";photo=" + dir / "photo.png"}),
            0);
  const cv::Mat figure = cv::imread(output, cv::IMREAD_COLOR);
  ASSERT_FALSE(figure.empty());
  EXPECT_GT(figure.cols, 3 * figure.rows / 2);  // three panels side by side
  // The first panel's height under its caption, then the colour bar of the depth panel.
  const cv::Mat bar = DrawColourBar(1.0, 2.0, 480);
  EXPECT_EQ(figure.rows, view.height + 26 + bar.rows);
  // The cloud panel (the first, the camera's size) holds drawn (grey) points, not only background.
  const cv::Mat cloud_panel = figure(cv::Rect(0, 26, view.width, view.height));
  cv::Mat grey;
  cv::inRange(cloud_panel, cv::Scalar(60, 60, 60), cv::Scalar(100, 100, 100), grey);
  EXPECT_GT(cv::countNonZero(grey), static_cast<int>(cloud_panel.total() / 4));
  EXPECT_THROW(RunCommand({"render_figure", "--output_path", output, "--panels", "x=" + dir / "missing.png"}),
               std::runtime_error);
  EXPECT_THROW(RunCommand({"render_figure", "--output_path", output, "--panels", "nocaption"}), std::invalid_argument);
}

}  // namespace
}  // namespace mvs
