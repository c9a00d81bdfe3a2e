// SPDX-License-Identifier: BSD-3-Clause
#include "colmap_plugin/formats/mat_file.h"

#include "colmap_plugin/formats/testing/temp_dir.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

namespace mvs {
namespace {

TEST(MatFile, WritesColmapLayoutExactly) {
  TempDir dir;
  MatFile mat(3, 2, 2);
  for (int c = 0; c < 2; ++c)
    for (int r = 0; r < 2; ++r)
      for (int x = 0; x < 3; ++x) mat.at(r, x, c) = 100.0f * c + 10.0f * r + x;
  WriteMatFile(dir / "m.bin", mat);
  const std::string bytes = ReadFileBytes(dir / "m.bin");
  ASSERT_EQ(bytes.substr(0, 6), "3&2&2&");  // nothing after the last '&'
  ASSERT_EQ(bytes.size(), 6 + 12 * sizeof(float));
  std::vector<float> values(12);
  std::memcpy(values.data(), bytes.data() + 6, 12 * sizeof(float));
  // Planar: channel-major, then row-major.
  const std::vector<float> expected = {0, 1, 2, 10, 11, 12, 100, 101, 102, 110, 111, 112};
  EXPECT_EQ(values, expected);
  EXPECT_EQ(CountTemporaryFiles(dir.path()), 0);
}

TEST(MatFile, RoundTrip) {
  TempDir dir;
  MatFile mat(64, 48, 3);
  for (size_t i = 0; i < mat.data().size(); ++i) mat.data()[i] = std::sin(0.1f * i);
  WriteMatFile(dir / "normal.bin", mat);
  const MatFile read = ReadMatFile(dir / "normal.bin", 3);
  EXPECT_EQ(read.width(), 64);
  EXPECT_EQ(read.height(), 48);
  EXPECT_EQ(read.channels(), 3);
  EXPECT_EQ(read.data(), mat.data());
}

TEST(MatFile, RejectsTruncatedOversizedAndWrongChannels) {
  TempDir dir;
  WriteMatFile(dir / "d.bin", MatFile(10, 5, 1, 2.0f));
  const std::string good = ReadFileBytes(dir / "d.bin");

  WriteFileBytes(dir / "t.bin", good.substr(0, good.size() - 4));
  std::string error = ErrorOf([&] { ReadMatFile(dir / "t.bin"); });
  EXPECT_NE(error.find("t.bin"), std::string::npos);
  EXPECT_NE(error.find("truncated"), std::string::npos) << error;

  // The classic mistake: a newline after the header.
  WriteFileBytes(dir / "o.bin", "10&5&1&\n" + good.substr(6));
  error = ErrorOf([&] { ReadMatFile(dir / "o.bin"); });
  EXPECT_NE(error.find("oversized"), std::string::npos) << error;

  error = ErrorOf([&] { ReadMatFile(dir / "d.bin", 3); });
  EXPECT_NE(error.find("has 1 channels, expected 3"), std::string::npos) << error;

  WriteFileBytes(dir / "h.bin", "10x5&1&" + good.substr(6));
  EXPECT_NE(ErrorOf([&] { ReadMatFile(dir / "h.bin"); }).find("not a COLMAP matrix file"), std::string::npos);
  WriteFileBytes(dir / "z.bin", "0&5&1&");
  EXPECT_NE(ErrorOf([&] { ReadMatFile(dir / "z.bin"); }).find("implausible"), std::string::npos);
  EXPECT_NE(ErrorOf([&] { ReadMatFile(dir / "missing.bin"); }).find("cannot open"), std::string::npos);
}

TEST(MatFile, RejectsNonFiniteValues) {
  TempDir dir;
  MatFile mat(4, 4, 1, 1.0f);
  mat.at(2, 3) = std::numeric_limits<float>::quiet_NaN();
  // Writing NaN is refused (fusion would emit NaN points) and leaves nothing behind.
  EXPECT_NE(ErrorOf([&] { WriteMatFile(dir / "nan.bin", mat); }).find("non-finite"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(dir / "nan.bin"));
  EXPECT_EQ(CountTemporaryFiles(dir.path()), 0);
  // Reading a NaN someone else wrote names the pixel.
  std::string bytes = "4&4&1&";
  bytes.append(reinterpret_cast<const char*>(mat.data().data()), mat.data().size() * sizeof(float));
  WriteFileBytes(dir / "nan.bin", bytes);
  const std::string error = ErrorOf([&] { ReadMatFile(dir / "nan.bin"); });
  EXPECT_NE(error.find("row 2, column 3"), std::string::npos) << error;
}

TEST(MatFile, OverwriteIsAtomic) {
  TempDir dir;
  WriteMatFile(dir / "d.bin", MatFile(8, 8, 1, 1.0f));
  MatFile bad(8, 8, 1, 5.0f);
  bad.at(0, 0) = std::numeric_limits<float>::infinity();
  EXPECT_THROW(WriteMatFile(dir / "d.bin", bad), std::runtime_error);
  // The earlier result is intact.
  EXPECT_EQ(ReadMatFile(dir / "d.bin").at(4, 4), 1.0f);
}

TEST(MatFile, ParsesBytesAndNamesTheSource) {
  std::string bytes = "2&1&1&";
  const std::vector<float> values = {1.5f, 2.5f};
  bytes.append(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(float));
  const MatFile mat = ParseMatFile(bytes, "in-memory.bin", 1);
  EXPECT_EQ(mat.width(), 2);
  EXPECT_EQ(mat.at(0, 1), 2.5f);
  const std::string error = ErrorOf([&] { ParseMatFile(bytes.substr(0, 9), "in-memory.bin"); });
  EXPECT_NE(error.find("in-memory.bin: truncated"), std::string::npos) << error;
}

}  // namespace
}  // namespace mvs
