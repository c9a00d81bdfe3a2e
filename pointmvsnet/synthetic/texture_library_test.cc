// SPDX-License-Identifier: BSD-3-Clause
#include "pointmvsnet/synthetic/texture_library.h"

#include <gtest/gtest.h>

#include <set>

namespace mvs {
namespace {

TEST(TextureSplitTest, DependsOnTheNameOnlyAndCoversEverySplit) {
  int counts[3] = {0, 0, 0};
  for (int i = 0; i < 2000; ++i) {
    std::string name = "photo/";
    for (int k = i; k > 0 || name.size() == 6; k /= 26) name += static_cast<char>('a' + k % 26);
    const TextureSplit split = SplitOfTexture(name);
    EXPECT_EQ(split, SplitOfTexture(name));
    ASSERT_NE(split, TextureSplit::kAll);
    ++counts[static_cast<int>(split)];
  }
  EXPECT_NEAR(counts[0], 1600, 120);
  EXPECT_NEAR(counts[1], 200, 60);
  EXPECT_NEAR(counts[2], 200, 60);
  EXPECT_EQ(TextureSplitFromName("validation"), TextureSplit::kValidation);
  EXPECT_EQ(TextureSplitName(TextureSplit::kTest), "test");
  EXPECT_THROW(TextureSplitFromName("training"), std::runtime_error);
}

TEST(TextureSplitTest, PhotosOfOneSubjectShareASplit) {
  const std::vector<std::pair<std::string, std::string>> pairs = {
      {"opencv/aloeL", "opencv/aloeR"},
      {"opencv/leuvenA", "opencv/leuvenB"},
      {"opencv/basketball1", "opencv/basketball2"},
      {"skimage/motorcycle_left", "skimage/motorcycle_right"},
      {"opencv/box", "opencv/box_in_scene"},
      {"opencv/left", "opencv/right"},
      {"opencv/ela_original", "opencv/ela_modified"},
      {"opencv/Blender_Suzanne1", "opencv/Blender_Suzanne2"}};
  for (const auto& [a, b] : pairs) {
    EXPECT_EQ(TextureGroup(a), TextureGroup(b)) << a << " / " << b;
    EXPECT_EQ(SplitOfTexture(a), SplitOfTexture(b)) << a << " / " << b;
  }
  EXPECT_NE(TextureGroup("wallpapers/Autumn"), TextureGroup("wallpapers/Altai"));
  EXPECT_EQ(TextureGroup("opencv/box"), "opencv/box");
}

TEST(TextureLibraryTest, SplitsOfInstalledPhotosDoNotOverlapAndCoverAll) {
  const TextureLibrary library;
  ASSERT_GE(library.files().size(), 20u);
  std::set<std::string> seen;
  size_t total = 0;
  for (const TextureSplit split : {TextureSplit::kTrain, TextureSplit::kValidation, TextureSplit::kTest}) {
    for (const auto& file : library.FilesOfSplit(split)) {
      EXPECT_TRUE(seen.insert(file.name).second) << file.name << " is in two splits";
      ++total;
    }
  }
  EXPECT_EQ(total, library.files().size());
  EXPECT_EQ(library.FilesOfSplit(TextureSplit::kAll).size(), library.files().size());
  // Several resolutions of one wallpaper are one texture.
  std::set<std::string> names;
  for (const auto& file : library.files()) EXPECT_TRUE(names.insert(file.name).second) << file.name;
}

TEST(TextureLibraryTest, PickIsDeterministicAndStaysInItsSplit) {
  const TextureLibrary library;
  const auto a = library.Pick(TextureSplit::kTest, 3, 42);
  const auto b = library.Pick(TextureSplit::kTest, 3, 42);
  ASSERT_EQ(a.size(), 3u);
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i]->name, b[i]->name);
    EXPECT_EQ(SplitOfTexture(a[i]->name), TextureSplit::kTest);
    EXPECT_LE(std::max(a[i]->levels[0].cols, a[i]->levels[0].rows), 1024);
  }
  EXPECT_THROW(TextureLibrary({"/nonexistent/texture/folder"}), std::runtime_error);
}

TEST(TextureTest, PyramidHalvesEachLevel) {
  const auto texture = MakeNoiseTexture("noise", 256, 3);
  ASSERT_GE(texture->levels.size(), 5u);
  for (size_t i = 1; i < texture->levels.size(); ++i) {
    EXPECT_EQ(texture->levels[i].cols, texture->levels[i - 1].cols / 2);
    EXPECT_EQ(texture->levels[i].type(), CV_8UC3);
  }
  const auto again = MakeNoiseTexture("noise", 256, 3);
  EXPECT_EQ(cv::norm(texture->levels[0], again->levels[0], cv::NORM_INF), 0.0);
  cv::Scalar mean, stddev;
  cv::meanStdDev(texture->levels[0], mean, stddev);
  EXPECT_GT(stddev[0], 10.0);  // has texture
}

}  // namespace
}  // namespace mvs
