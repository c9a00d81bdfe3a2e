// SPDX-License-Identifier: BSD-3-Clause
#include "view_selection/view_score.h"

#include "colmap_plugin/formats/testing/temp_dir.h"

#include <gtest/gtest.h>

#include <cmath>

namespace mvs {
namespace {

// A workspace on disk whose cameras look down +z from given centres, with points seen by chosen views.
class ViewScoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const Camera camera = Camera::Pinhole(1, 64, 48, 50, 50, 32, 24);
    model_.cameras[1] = camera;
  }
  void AddView(uint32_t id, const std::string& name, const Eigen::Vector3d& center) {
    Image image;
    image.image_id = id;
    image.camera_id = 1;
    image.name = name;
    image.SetPose(Eigen::Matrix3d::Identity(), -center);
    model_.images[id] = image;
  }
  void AddPoint(uint64_t id, const Eigen::Vector3d& xyz, const std::vector<uint32_t>& image_ids) {
    Point3D point;
    point.point3D_id = id;
    point.xyz = xyz;
    for (const uint32_t image_id : image_ids) {
      Image& image = model_.images.at(image_id);
      point.track.push_back({image_id, static_cast<uint32_t>(image.points2D.size())});
      image.points2D.emplace_back(10.0, 10.0);
      image.point3D_ids.push_back(static_cast<int64_t>(id));
    }
    model_.points3D[id] = point;
  }
  Workspace Write(const std::string& patch_match_cfg = "") {
    WriteSparseModelBinary(model_, dir_ / "sparse");
    if (!patch_match_cfg.empty()) WriteFileAtomically(dir_ / "stereo/patch-match.cfg", patch_match_cfg);
    return Workspace(dir_.path(), /*check_images=*/false);
  }
  // A point on the z axis whose angle between the centres (0,0,0) and (1,0,0) is `theta_deg`.
  static Eigen::Vector3d PointAtAngle(double theta_deg) {
    return Eigen::Vector3d(0.0, 0.0, 1.0 / std::tan(theta_deg * M_PI / 180.0));
  }

  TempDir dir_;
  SparseModel model_;
};

TEST(TriangulationAngleWeight, MatchesMvsnetGaussian) {
  EXPECT_DOUBLE_EQ(TriangulationAngleWeight(5.0), 1.0);
  EXPECT_NEAR(TriangulationAngleWeight(4.0), std::exp(-0.5), 1e-12);   // sigma 1 below theta0
  EXPECT_NEAR(TriangulationAngleWeight(15.0), std::exp(-0.5), 1e-12);  // sigma 10 above theta0
  EXPECT_NEAR(TriangulationAngleWeight(25.0), std::exp(-2.0), 1e-12);
}

TEST_F(ViewScoreTest, MatchesHandComputedScores) {
  AddView(1, "ref.png", {0, 0, 0});
  AddView(2, "right.png", {1, 0, 0});
  AddView(3, "far.png", {0, 0, -100});  // on the same axis: angle ~0 for the on-axis points
  AddView(4, "alone.png", {5, 5, 0});
  AddPoint(1, PointAtAngle(5.0), {1, 2, 3});
  AddPoint(2, PointAtAngle(15.0), {1, 2});
  AddPoint(3, PointAtAngle(4.0), {2, 1});
  AddPoint(4, Eigen::Vector3d(3, 3, 20), {4, 2});  // not seen by the reference
  const Workspace workspace = Write();

  const std::vector<double> scores = ComputeViewScores(workspace, workspace.ViewIndex("ref.png"));
  ASSERT_EQ(scores.size(), 4u);
  EXPECT_DOUBLE_EQ(scores[workspace.ViewIndex("ref.png")], 0.0);
  EXPECT_NEAR(scores[workspace.ViewIndex("right.png")], 1.0 + 2.0 * std::exp(-0.5), 1e-9);
  // far.png and ref.png lie on the point's axis: theta = 0, G = exp(-25 / 2).
  EXPECT_NEAR(scores[workspace.ViewIndex("far.png")], std::exp(-12.5), 1e-9);
  EXPECT_DOUBLE_EQ(scores[workspace.ViewIndex("alone.png")], 0.0);
}

TEST_F(ViewScoreTest, HonoursPatchMatchEntries) {
  AddView(1, "a.png", {0, 0, 0});
  AddView(2, "b.png", {1, 0, 0});
  AddView(3, "c.png", {0, 0, -100});
  AddView(4, "d.png", {5, 5, 0});
  AddPoint(1, PointAtAngle(5.0), {1, 2, 3});
  AddPoint(2, PointAtAngle(15.0), {1, 2});
  const Workspace workspace = Write("a.png\n__auto__, 5\nb.png\n__all__\nc.png\nd.png, a.png\nd.png\n__auto__, 1\n");

  const std::vector<SourceViewSelection> selections = SelectSourceViews(workspace);
  ASSERT_EQ(selections.size(), 4u);
  // __auto__, 5: only views sharing points, best first (d.png shares none).
  ASSERT_EQ(selections[0].reference_name, "a.png");
  ASSERT_EQ(selections[0].sources.size(), 2u);
  EXPECT_EQ(selections[0].sources[0].name, "b.png");
  EXPECT_EQ(selections[0].sources[1].name, "c.png");
  EXPECT_GT(selections[0].sources[0].score, selections[0].sources[1].score);
  // __all__: every other view, ranked, zero scores last.
  ASSERT_EQ(selections[1].sources.size(), 3u);
  EXPECT_EQ(selections[1].sources[0].name, "a.png");
  EXPECT_EQ(selections[1].sources[1].name, "c.png");
  EXPECT_EQ(selections[1].sources[2].name, "d.png");
  EXPECT_DOUBLE_EQ(selections[1].sources[2].score, 0.0);
  // Explicit list: the file's order is kept, even against the score.
  ASSERT_EQ(selections[2].sources.size(), 2u);
  EXPECT_EQ(selections[2].sources[0].name, "d.png");
  EXPECT_EQ(selections[2].sources[1].name, "a.png");
  // __auto__ with nothing shared: no sources.
  EXPECT_TRUE(selections[3].sources.empty());
}

TEST_F(ViewScoreTest, AutoCountLimitsSources) {
  AddView(1, "a.png", {0, 0, 0});
  AddView(2, "b.png", {1, 0, 0});
  AddView(3, "c.png", {-1, 0, 0});
  AddView(4, "d.png", {0, 1, 0});
  AddPoint(1, PointAtAngle(5.0), {1, 2, 3, 4});
  AddPoint(2, PointAtAngle(15.0), {1, 2});
  const Workspace workspace = Write("a.png\n__auto__, 1\n");
  const std::vector<SourceViewSelection> selections = SelectSourceViews(workspace);
  ASSERT_EQ(selections.size(), 1u);
  ASSERT_EQ(selections[0].sources.size(), 1u);
  EXPECT_EQ(selections[0].sources[0].name, "b.png");
}

TEST_F(ViewScoreTest, ExplicitListNamingTheReferenceIsAnError) {
  AddView(1, "a.png", {0, 0, 0});
  AddView(2, "b.png", {1, 0, 0});
  AddPoint(1, PointAtAngle(5.0), {1, 2});
  const Workspace workspace = Write("a.png\nb.png, a.png\n");
  try {
    SelectSourceViews(workspace);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("a.png"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace mvs
