// SPDX-License-Identifier: BSD-3-Clause
#include "colmap_plugin/formats/key_value_file.h"

#include "colmap_plugin/formats/testing/temp_dir.h"

#include <gtest/gtest.h>

#include <fstream>
#include <stdexcept>
#include <string>

namespace mvs {
namespace {

TEST(KeyValueFile, TheFirstLineOfTheKeyGivesItsValue) {
  TempDir dir;
  const std::string path = dir / "scene_info.txt";
  std::ofstream(path) << "# a scene\nscene rgbd_000+rgbd_001\nnum_views 3\nextent 2.5 m\nextent 9\nsourceless\n";
  EXPECT_EQ(KeyValueFileValue(path, "scene"), "rgbd_000+rgbd_001");
  EXPECT_DOUBLE_EQ(KeyValueFileNumber(path, "extent"), 2.5);  // the first line, its first word
  EXPECT_EQ(KeyValueFileNumber(path, "num_views"), 3);
  EXPECT_THROW(KeyValueFileValue(path, "sourceless"), std::runtime_error);  // a key without a value
  try {
    KeyValueFileNumber(path, "scene");
    FAIL() << "expected an error";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("'scene' is not a number"), std::string::npos) << error.what();
  }
  try {
    KeyValueFileValue(path, "depth_range");
    FAIL() << "expected an error";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find(path + ": no 'depth_range' line"), std::string::npos) << error.what();
  }
  EXPECT_THROW(KeyValueFileValue(dir / "missing.txt", "extent"), std::runtime_error);
}

}  // namespace
}  // namespace mvs
