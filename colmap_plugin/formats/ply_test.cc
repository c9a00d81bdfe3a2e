// SPDX-License-Identifier: BSD-3-Clause
#include "colmap_plugin/formats/ply.h"

#include "colmap_plugin/formats/testing/temp_dir.h"

#include <gtest/gtest.h>

#include <cstring>

namespace mvs {
namespace {

TEST(Ply, FusedCloudRoundTripsInColmapsLayout) {
  TempDir dir;
  PlyData cloud;
  cloud.vertices = {{1.0f, 2.0f, 3.0f}, {-4.5f, 0.25f, 1e-3f}};
  cloud.normals = {{0, 0, -1}, {0.6f, 0.8f, 0}};
  cloud.colors = {{{255, 0, 7}}, {{1, 2, 3}}};
  const std::string path = dir / "fused.ply";
  WritePly(path, cloud);
  const std::string bytes = ReadFileBytes(path);
  const std::string header =
      "ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
      "property float z\nproperty float nx\nproperty float ny\nproperty float nz\nproperty uchar red\n"
      "property uchar green\nproperty uchar blue\nend_header\n";
  ASSERT_EQ(bytes.substr(0, header.size()), header);
  EXPECT_EQ(bytes.size(), header.size() + 2 * 27);
  const PlyData read = ReadPly(path);
  ASSERT_EQ(read.vertices.size(), 2u);
  EXPECT_EQ(read.vertices[1], cloud.vertices[1]);
  EXPECT_EQ(read.normals[1], cloud.normals[1]);
  EXPECT_EQ(read.colors[0], cloud.colors[0]);
  EXPECT_TRUE(read.faces.empty());
  EXPECT_EQ(ReadPlyVertexCount(path), 2u);
}

TEST(Ply, MeshRoundTrips) {
  TempDir dir;
  PlyData mesh;
  mesh.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
  mesh.faces = {{0, 1, 2}, {2, 1, 3}};
  WritePly(dir / "mesh.ply", mesh);
  const PlyData read = ReadPly(dir / "mesh.ply");
  EXPECT_EQ(read.vertices.size(), 4u);
  EXPECT_TRUE(read.normals.empty());
  EXPECT_TRUE(read.colors.empty());
  ASSERT_EQ(read.faces.size(), 2u);
  EXPECT_EQ(read.faces[1], Eigen::Vector3i(2, 1, 3));
}

TEST(Ply, ReadsAsciiWithQuadsAndExtraProperties) {
  TempDir dir;
  WriteFileBytes(dir / "quad.ply",
                 "ply\r\nformat ascii 1.0\r\ncomment made by hand\r\nelement vertex 4\r\nproperty double x\r\n"
                 "property double y\r\nproperty double z\r\nproperty float s\r\nelement face 1\r\n"
                 "property list uchar uint vertex_indices\r\nproperty uchar flags\r\nend_header\r\n"
                 "0 0 0 9\n1 0 0 9\n1 1 0 9\n0 1 0 9\n4 0 1 2 3 7\n");
  const PlyData read = ReadPly(dir / "quad.ply");
  ASSERT_EQ(read.vertices.size(), 4u);
  EXPECT_EQ(read.vertices[2], Eigen::Vector3f(1, 1, 0));
  ASSERT_EQ(read.faces.size(), 2u);  // fan-triangulated
  EXPECT_EQ(read.faces[0], Eigen::Vector3i(0, 1, 2));
  EXPECT_EQ(read.faces[1], Eigen::Vector3i(0, 2, 3));
}

TEST(Ply, ReadsBigEndian) {
  TempDir dir;
  std::string bytes =
      "ply\nformat binary_big_endian 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
      "property float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n";
  for (const float v : {1.5f, -2.0f, 8.0f}) {
    unsigned char raw[4];
    std::memcpy(raw, &v, 4);
    for (int k = 3; k >= 0; --k) bytes.push_back(static_cast<char>(raw[k]));
  }
  bytes += std::string("\x0a\x14\x1e", 3);
  WriteFileBytes(dir / "be.ply", bytes);
  const PlyData read = ReadPly(dir / "be.ply");
  ASSERT_EQ(read.vertices.size(), 1u);
  EXPECT_EQ(read.vertices[0], Eigen::Vector3f(1.5f, -2.0f, 8.0f));
  EXPECT_EQ(read.colors[0], (std::array<uint8_t, 3>{10, 20, 30}));
}

TEST(Ply, BadFilesAreClearErrors) {
  TempDir dir;
  PlyData cloud;
  cloud.vertices = {{1, 2, 3}, {4, 5, 6}};
  WritePly(dir / "ok.ply", cloud);
  const std::string bytes = ReadFileBytes(dir / "ok.ply");
  WriteFileBytes(dir / "truncated.ply", bytes.substr(0, bytes.size() - 5));
  const auto expect_error = [&](const std::string& path, const std::string& text) {
    try {
      ReadPly(path);
      FAIL() << "expected an error for " << path;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
  };
  expect_error(dir / "truncated.ply", "truncated");
  expect_error(dir / "missing.ply", "cannot open");
  WriteFileBytes(dir / "notply.ply", "solid stl\n");
  expect_error(dir / "notply.ply", "not a PLY");
  WriteFileBytes(dir / "badface.ply",
                 "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                 "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 5\n");
  expect_error(dir / "badface.ply", "vertex 5");
  PlyData bad = cloud;
  bad.normals = {{0, 0, 1}};
  EXPECT_THROW(WritePly(dir / "bad.ply", bad), std::runtime_error);
}

// Inputs found by fuzzing ParsePly (tests/fuzz/corpus/ply/crash-*).
TEST(Ply, AbsurdCountsAndIndicesAreClearErrors) {
  const std::string head =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\n";
  const std::string vertices = "0 0 0\n1 0 0\n0 1 0\n";
  const auto error_of = [](const std::string& bytes) { return ErrorOf([&] { ParsePly(bytes, "in-memory.ply"); }); };
  // A vertex index outside int's range was converted anyway (undefined behaviour; on x86 the error then
  // named vertex -2147483648).
  std::string error = error_of(head + "element face 1\nproperty list uchar uint vertex_indices\nend_header\n" +
                               vertices + "3 0 1 4026531840\n");
  EXPECT_NE(error.find("in-memory.ply"), std::string::npos) << error;
  EXPECT_NE(error.find("bad vertex index 4026531840"), std::string::npos) << error;
  // So was a list length of 1e300.
  error = error_of(head + "element face 1\nproperty list float int vertex_indices\nend_header\n" + vertices +
                   "1e300 0 1 2\n");
  EXPECT_NE(error.find("list of 1e+300 entries"), std::string::npos) << error;
  // An element count that overflows was read as the largest long long, and the reader looped over it.
  error = error_of(head + "element junk 22222222222222222222222222\nend_header\n" + vertices);
  EXPECT_NE(error.find("malformed element"), std::string::npos) << error;
  // More vertices than the data can hold: an error before anything is reserved (this asked for 48 GB).
  error = error_of(
      "ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nproperty float x\n"
      "property float y\nproperty float z\nend_header\n");
  EXPECT_NE(error.find("declares 4000000000 vertex elements"), std::string::npos) << error;
}

TEST(Ply, ElementsWithoutPropertiesHoldNoData) {
  // Any number of them, without looping over the count.
  const PlyData read = ParsePly(
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement junk 9000000000000000000\nend_header\n0 0 0\n1 0 0\n0 1 0\n",
      "in-memory.ply");
  EXPECT_EQ(read.vertices.size(), 3u);
}

}  // namespace
}  // namespace mvs
