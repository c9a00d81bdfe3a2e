// SPDX-License-Identifier: BSD-3-Clause
// What the known-pose SfM does besides running COLMAP: the database's ids on the known poses, the sqlite3 output it
// reads them from, and the scene checks before any step. The whole run through the real COLMAP is the e2e test
// pointmvsnet/synthetic/sparse_from_known_poses_test.cc.
#include "pointmvsnet/research/known_pose_sfm.h"

#include "colmap_plugin/formats/testing/temp_dir.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

namespace mvs {
namespace {

namespace fs = std::filesystem;

SparseModel KnownModel() {
  SparseModel model;
  model.cameras[7] = Camera::Pinhole(7, 64, 48, 50, 51, 32, 24);
  for (uint32_t id : {3, 9}) {
    Image image;
    image.image_id = id;
    image.camera_id = 7;
    image.name = id == 3 ? "b.png" : "a.png";
    image.qvec = Eigen::Vector4d(0.9, 0.1, -0.3, 0.2).normalized();
    image.tvec = Eigen::Vector3d(0.1 * id, -0.2, 1.5);
    image.points2D = {Eigen::Vector2d(1, 2)};
    image.point3D_ids = {kInvalidPoint3DId};
    model.images[id] = image;
  }
  return model;
}

TEST(KnownPoseSfm, TheDatabasesIdsGoOnTheKnownPoses) {
  const SparseModel known = KnownModel();
  const SparseModel model = KnownPosesWithDatabaseIds(known, {{"a.png", 1}, {"b.png", 2}}, 1);
  ASSERT_EQ(model.cameras.size(), 1u);
  EXPECT_EQ(model.cameras.at(1).params, known.cameras.at(7).params);
  ASSERT_EQ(model.images.size(), 2u);
  EXPECT_EQ(model.images.at(1).name, "a.png");
  EXPECT_EQ(model.images.at(1).tvec, known.images.at(9).tvec);
  EXPECT_EQ(model.images.at(2).qvec, known.images.at(3).qvec);
  EXPECT_EQ(model.images.at(2).camera_id, 1u);
  EXPECT_TRUE(model.images.at(2).points2D.empty());  // point_triangulator finds its own
  try {
    KnownPosesWithDatabaseIds(known, {{"a.png", 1}}, 1);
    ADD_FAILURE() << "an image missing from the database passed";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("b.png of the known model is not in the database"), std::string::npos);
  }
  try {
    KnownPosesWithDatabaseIds(known, {{"a.png", 1}, {"b.png", 2}, {"c.png", 3}}, 1);
    ADD_FAILURE() << "a database image without a pose passed";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("database image c.png has no known pose"), std::string::npos);
  }
}

TEST(KnownPoseSfm, ReadsSqlitesIdsAndNamesAndNamesABadLine) {
  const auto images = ParseDatabaseImages("1|a.png\n2|sub/b c.png\n\n", "db");
  EXPECT_EQ(images, (std::map<std::string, uint32_t>{{"a.png", 1}, {"sub/b c.png", 2}}));
  for (const std::string bad : {"a.png\n", "x|a.png\n", "0|a.png\n", "1|\n", "|a.png\n", "1|a.png\n2|a.png\n"}) {
    EXPECT_THROW(ParseDatabaseImages(bad, "db"), std::runtime_error) << bad;
  }
  try {
    ParseDatabaseImages("1|a.png\n2x|b.png\n", "the.db");
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("the.db: line 2"), std::string::npos) << error.what();
  }
}

TEST(KnownPoseSfm, ChecksTheSceneBeforeAnyStep) {
  TempDir dir;
  const fs::path scene = fs::path(dir.path()) / "scene";
  KnownPoseSfmOptions options;
  options.scene_path = scene.string();
  options.output_path = (fs::path(dir.path()) / "dense").string();
  auto expect_error = [&](const std::string& part) {
    try {
      options.Check();
      ADD_FAILURE() << "passed, expected: " << part;
    } catch (const std::invalid_argument& error) {
      EXPECT_NE(std::string(error.what()).find(part), std::string::npos) << error.what();
    }
  };
  expect_error("scene/images: no such folder");
  fs::create_directories(scene / "images");
  expect_error("needs cameras.txt and images.txt");
  SparseModel model = KnownModel();
  fs::create_directories(scene / "sparse");
  model.cameras[8] = Camera::Pinhole(8, 64, 48, 50, 51, 32, 24);
  WriteSparseModelText(model, (scene / "sparse").string());
  expect_error("cameras.txt: expected exactly one camera, found 2");
  model.cameras.erase(8);
  model.cameras[7].model = CameraModel::kSimplePinhole;
  model.cameras[7].params = {50, 32, 24};
  WriteSparseModelText(model, (scene / "sparse").string());
  expect_error("expected a PINHOLE camera, found SIMPLE_PINHOLE");
  model.cameras[7] = Camera::Pinhole(7, 64, 48, 50, 51, 32, 24);
  WriteSparseModelText(model, (scene / "sparse").string());
  EXPECT_NO_THROW(options.Check());
  options.output_path = scene.string();
  expect_error("--output_path must differ from --scene_path");
  // A COLMAP that is not there is named, before anything is written.
  options.output_path = (fs::path(dir.path()) / "dense").string();
  options.colmap_path = (fs::path(dir.path()) / "no_colmap").string();
  try {
    TriangulateKnownPoses(options);
    ADD_FAILURE() << "ran without COLMAP";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("no_colmap"), std::string::npos) << error.what();
  }
}

}  // namespace
}  // namespace mvs
