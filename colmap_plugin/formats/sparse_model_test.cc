// SPDX-License-Identifier: BSD-3-Clause
#include "colmap_plugin/formats/sparse_model.h"

#include "colmap_plugin/formats/testing/temp_dir.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

namespace mvs {
namespace {

SparseModel MakeModel() {
  SparseModel model;
  const Camera pinhole = Camera::Pinhole(1, 640, 480, 500.25, 501.5, 320.125, 239.875);
  model.cameras[1] = pinhole;
  Camera simple;
  simple.camera_id = 7;
  simple.model = CameraModel::kSimplePinhole;
  simple.width = 320;
  simple.height = 240;
  simple.params = {300, 160, 120};
  model.cameras[7] = simple;

  for (uint32_t id : {1u, 2u, 5u}) {
    Image image;
    image.image_id = id;
    image.camera_id = id == 5 ? 7 : 1;
    image.name = id == 5 ? "sub dir/image 5.png" : "img" + std::to_string(id) + ".jpg";
    const Eigen::Matrix3d R = Eigen::AngleAxisd(0.1 * id, Eigen::Vector3d(0.2, 1, 0.3).normalized()).toRotationMatrix();
    image.SetPose(R, Eigen::Vector3d(0.5 * id, -0.25, 1.0 / 3.0));
    image.points2D = {{10.5, 20.25}, {100.125, 200.0}, {3, 4}};
    image.point3D_ids = {11, kInvalidPoint3DId, 12};
    model.images[id] = image;
  }
  for (uint64_t id : {11ull, 12ull}) {
    Point3D point;
    point.point3D_id = id;
    point.xyz = Eigen::Vector3d(1.0 / id, 2.5, -3.75);
    point.rgb = {static_cast<uint8_t>(id), 128, 255};
    point.error = 0.5;
    const uint32_t idx = id == 11 ? 0 : 2;
    point.track = {{1, idx}, {2, idx}, {5, idx}};
    model.points3D[id] = point;
  }
  return model;
}

void ExpectModelsEqual(const SparseModel& a, const SparseModel& b) {
  ASSERT_EQ(a.cameras.size(), b.cameras.size());
  for (const auto& [id, camera] : a.cameras) {
    const Camera& other = b.cameras.at(id);
    EXPECT_EQ(camera.model, other.model);
    EXPECT_EQ(camera.width, other.width);
    EXPECT_EQ(camera.height, other.height);
    EXPECT_EQ(camera.params, other.params);
  }
  ASSERT_EQ(a.images.size(), b.images.size());
  for (const auto& [id, image] : a.images) {
    const Image& other = b.images.at(id);
    EXPECT_EQ(image.name, other.name);
    EXPECT_EQ(image.camera_id, other.camera_id);
    EXPECT_EQ(image.qvec, other.qvec);
    EXPECT_EQ(image.tvec, other.tvec);
    EXPECT_EQ(image.points2D, other.points2D);
    EXPECT_EQ(image.point3D_ids, other.point3D_ids);
  }
  ASSERT_EQ(a.points3D.size(), b.points3D.size());
  for (const auto& [id, point] : a.points3D) {
    const Point3D& other = b.points3D.at(id);
    EXPECT_EQ(point.xyz, other.xyz);
    EXPECT_EQ(point.rgb, other.rgb);
    EXPECT_EQ(point.error, other.error);
    ASSERT_EQ(point.track.size(), other.track.size());
    for (size_t i = 0; i < point.track.size(); ++i) {
      EXPECT_EQ(point.track[i].image_id, other.track[i].image_id);
      EXPECT_EQ(point.track[i].point2D_idx, other.track[i].point2D_idx);
    }
  }
}

TEST(SparseModel, BinaryRoundTripIsExact) {
  TempDir dir;
  const SparseModel model = MakeModel();
  WriteSparseModelBinary(model, dir / "bin");
  ExpectModelsEqual(model, ReadSparseModelBinary(dir / "bin"));
  ExpectModelsEqual(model, ReadSparseModel(dir / "bin"));
  EXPECT_EQ(CountTemporaryFiles(dir.path()), 0);
}

TEST(SparseModel, TextRoundTripIsExact) {
  TempDir dir;
  const SparseModel model = MakeModel();
  WriteSparseModelText(model, dir / "txt");
  ExpectModelsEqual(model, ReadSparseModelText(dir / "txt"));
  ExpectModelsEqual(model, ReadSparseModel(dir / "txt"));
}

TEST(SparseModel, PoseConventionMatchesColmap) {
  Image image;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(2.5, Eigen::Vector3d(1, -2, 0.5).normalized()).toRotationMatrix();
  const Eigen::Vector3d t(1, 2, 3);
  image.SetPose(R, t);
  EXPECT_GE(image.qvec[0], 0.0);
  EXPECT_TRUE(image.R().isApprox(R, 1e-12));
  EXPECT_TRUE(image.ProjectionCenter().isApprox(-R.transpose() * t, 1e-12));
  // The camera centre maps to the camera-frame origin.
  EXPECT_LT((image.R() * image.ProjectionCenter() + image.tvec).norm(), 1e-12);
}

// COLMAP's own binary must read what we write, and we must read what it writes.
TEST(SparseModel, ColmapModelConverterAgrees) {
  TempDir dir;
  const SparseModel model = MakeModel();
  WriteSparseModelBinary(model, dir / "ours");
  std::filesystem::create_directories(dir / "colmap_txt");
  const std::string command = "colmap model_converter --input_path '" + (dir / "ours") + "' --output_path '" +
                              (dir / "colmap_txt") + "' --output_type TXT > '" + (dir / "log") + "' 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0) << ReadFileBytes(dir / "log");
  const SparseModel converted = ReadSparseModelText(dir / "colmap_txt");
  ASSERT_EQ(converted.images.size(), model.images.size());
  for (const auto& [id, image] : model.images) {
    EXPECT_EQ(converted.images.at(id).name, image.name);
    EXPECT_LT((converted.images.at(id).qvec - image.qvec).norm(), 1e-9);
    EXPECT_LT((converted.images.at(id).tvec - image.tvec).norm(), 1e-9);
    EXPECT_EQ(converted.images.at(id).point3D_ids, image.point3D_ids);
  }
  EXPECT_EQ(converted.cameras.at(1).params, model.cameras.at(1).params);
  EXPECT_EQ(converted.points3D.size(), 2u);
  EXPECT_EQ(converted.points3D.at(12).track.size(), 3u);
}

TEST(SparseModel, TruncatedBinaryNamesTheFile) {
  TempDir dir;
  WriteSparseModelBinary(MakeModel(), dir / "m");
  for (const std::string file : {"cameras.bin", "images.bin", "points3D.bin"}) {
    TempDir copy;
    std::filesystem::copy(dir / "m", copy / "m");
    const std::string bytes = ReadFileBytes(copy / ("m/" + file));
    WriteFileBytes(copy / ("m/" + file), bytes.substr(0, bytes.size() - 5));
    const std::string error = ErrorOf([&] { ReadSparseModel(copy / "m"); });
    EXPECT_NE(error.find(file), std::string::npos) << error;
    EXPECT_NE(error.find("truncated"), std::string::npos) << error;
  }
}

TEST(SparseModel, CorruptBinaryIsRejected) {
  TempDir dir;
  WriteSparseModelBinary(MakeModel(), dir / "m");
  // Trailing garbage.
  WriteFileBytes(dir / "m/cameras.bin", ReadFileBytes(dir / "m/cameras.bin") + "junk");
  EXPECT_NE(ErrorOf([&] { ReadSparseModel(dir / "m"); }).find("unexpected bytes"), std::string::npos);
  // A huge count must not allocate: it is checked against the file size.
  WriteSparseModelBinary(MakeModel(), dir / "m");
  std::string points = ReadFileBytes(dir / "m/points3D.bin");
  points[7] = '\x7f';
  WriteFileBytes(dir / "m/points3D.bin", points);
  const std::string error = ErrorOf([&] { ReadSparseModel(dir / "m"); });
  EXPECT_NE(error.find("points3D.bin"), std::string::npos) << error;
  EXPECT_NE(error.find("corrupt"), std::string::npos) << error;
  // Unknown camera model id.
  WriteSparseModelBinary(MakeModel(), dir / "m");
  std::string cameras = ReadFileBytes(dir / "m/cameras.bin");
  cameras[8 + 4] = 99;
  WriteFileBytes(dir / "m/cameras.bin", cameras);
  EXPECT_NE(ErrorOf([&] { ReadSparseModel(dir / "m"); }).find("unknown model id 99"), std::string::npos);
}

TEST(SparseModel, MalformedTextLineNamesFileAndLine) {
  TempDir dir;
  WriteSparseModelText(MakeModel(), dir / "m");
  std::string images = ReadFileBytes(dir / "m/images.txt");
  // Break the quaternion of the first image (line 5: after 4 header lines).
  const size_t line5 = images.find("\n1 ") + 1;
  images.replace(line5, 3, "1 x");
  WriteFileBytes(dir / "m/images.txt", images);
  const std::string error = ErrorOf([&] { ReadSparseModel(dir / "m"); });
  EXPECT_NE(error.find("images.txt: line 5"), std::string::npos) << error;

  WriteSparseModelText(MakeModel(), dir / "m");
  WriteFileBytes(dir / "m/cameras.txt", "1 PINHOLE 640 480 500 500 320\n");
  EXPECT_NE(ErrorOf([&] { ReadSparseModel(dir / "m"); }).find("cameras.txt: line 1: malformed or missing"),
            std::string::npos);
  WriteFileBytes(dir / "m/cameras.txt", "1 FISHEYE_X 640 480 500 500 320 240\n");
  EXPECT_NE(ErrorOf([&] { ReadSparseModel(dir / "m"); }).find("unknown camera model 'FISHEYE_X'"), std::string::npos);
}

TEST(SparseModel, BrokenReferencesAreRejected) {
  TempDir dir;
  SparseModel model = MakeModel();
  model.points3D.at(11).track.push_back({42, 0});
  WriteSparseModelText(model, dir / "m");
  EXPECT_NE(ErrorOf([&] { ReadSparseModel(dir / "m"); }).find("missing image 42"), std::string::npos);
}

TEST(SparseModel, MissingFolderOrFiles) {
  TempDir dir;
  EXPECT_NE(ErrorOf([&] { ReadSparseModel(dir / "nope"); }).find("does not exist"), std::string::npos);
  std::filesystem::create_directories(dir / "empty");
  EXPECT_NE(ErrorOf([&] { ReadSparseModel(dir / "empty"); }).find("no sparse model"), std::string::npos);
  WriteSparseModelBinary(MakeModel(), dir / "m");
  std::filesystem::remove(dir / "m/points3D.bin");
  EXPECT_NE(ErrorOf([&] { ReadSparseModel(dir / "m"); }).find("points3D.bin: cannot open"), std::string::npos);
}

TEST(SparseModel, BinaryFilesParseFromBytes) {
  TempDir dir;
  const SparseModel model = MakeModel();
  WriteSparseModelBinary(model, dir / "m");
  SparseModel parsed;
  parsed.cameras = ParseCamerasBinary(ReadFileBytes(dir / "m/cameras.bin"), "c.bin");
  parsed.images = ParseImagesBinary(ReadFileBytes(dir / "m/images.bin"), "i.bin");
  parsed.points3D = ParsePoints3DBinary(ReadFileBytes(dir / "m/points3D.bin"), "p.bin");
  ExpectModelsEqual(model, parsed);
  const std::string error = ErrorOf([] { ParseImagesBinary(std::string(3, '\0'), "i.bin"); });
  EXPECT_NE(error.find("i.bin: truncated"), std::string::npos) << error;
}

}  // namespace
}  // namespace mvs
