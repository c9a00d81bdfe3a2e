// SPDX-License-Identifier: BSD-3-Clause
// The map record: written whole, read back equal, differences named by key, damage named by file and line.
#include "colmap_plugin/formats/map_record.h"

#include "colmap_plugin/formats/testing/temp_dir.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace mvs {
namespace {

TEST(MapRecord, RoundTripsAndNamesEachDifference) {
  TempDir dir;
  MapRecord record;
  record.Set("method", "point_mvsnet");
  record.Set("sources", "b.png,c.png");
  record.Set("odd value", "a=b, c");  // only the first '=' separates
  const std::string path = dir / "stereo/records/a.png.txt";
  EXPECT_FALSE(ReadMapRecord(path).has_value());
  WriteMapRecord(path, record);
  const std::optional<MapRecord> read = ReadMapRecord(path);
  ASSERT_TRUE(read.has_value());
  EXPECT_EQ(read->values, record.values);
  EXPECT_EQ(read->DifferencesTo(record), "");

  MapRecord wanted = record;
  wanted.Set("method", "plane_sweep");
  wanted.values.erase("sources");
  wanted.Set("image_size", "640x480");
  EXPECT_EQ(read->DifferencesTo(wanted),
            "image_size (none) -> 640x480, method point_mvsnet -> plane_sweep, sources b.png,c.png -> (none)");
}

TEST(MapRecord, ADamagedRecordNamesTheFileAndLine) {
  TempDir dir;
  const std::string path = dir / "a.txt";
  std::ofstream(path) << "method=plane_sweep\nno equals sign\n";
  try {
    ReadMapRecord(path);
    FAIL() << "a damaged record must not read";
  } catch (const std::runtime_error& error) {
    EXPECT_EQ(std::string(error.what()), path + ": line 2 is not key=value (a damaged record)");
  }
  std::ofstream(path) << "method=a\nmethod=b\n";
  EXPECT_THROW(ReadMapRecord(path), std::runtime_error);
  std::filesystem::remove(path);
  std::filesystem::create_directory(path);
  EXPECT_THROW(ReadMapRecord(path), std::runtime_error);
}

}  // namespace
}  // namespace mvs
