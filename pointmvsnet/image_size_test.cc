// SPDX-License-Identifier: BSD-3-Clause
// The sizes a view is processed at: the network's grid (multiples of 8) and a stage's working resolution below the
// maps' (a share of their side, within a floor and a cap).
#include "pointmvsnet/image_size.h"

#include <gtest/gtest.h>

#include <stdexcept>

namespace mvs {
namespace {

TEST(WorkingResolution, AShareOfTheMapsSideWithinTheFloorAndTheCap) {
  const WorkingResolution half{0.5, 1280, 320};
  EXPECT_EQ(half.LongestSideFor(640), 320);
  EXPECT_EQ(half.LongestSideFor(1920), 960);
  EXPECT_EQ(half.LongestSideFor(2832), 1280);  // the cap
  EXPECT_EQ(half.LongestSideFor(500), 320);    // the floor
  EXPECT_EQ(half.LongestSideFor(320), -1);     // at the floor: the maps' size
  EXPECT_EQ(half.LongestSideFor(128), -1);     // below it: never above the maps
  const WorkingResolution full{1.0, -1, 320};
  EXPECT_EQ(full.LongestSideFor(2832), -1);
  const WorkingResolution capped{1.0, 1280, 320};
  EXPECT_EQ(capped.LongestSideFor(2832), 1280);
  EXPECT_EQ(capped.LongestSideFor(1280), -1);
}

TEST(WorkingResolution, TheStagesLimitFollowsTheMapsLimit) {
  const WorkingResolution half{0.5, 1280, 320};
  EXPECT_EQ(half.StageMaxImageSize(2832, 2128, -1), 1280);
  EXPECT_EQ(half.StageMaxImageSize(640, 480, -1), 320);
  EXPECT_EQ(half.StageMaxImageSize(640, 480, 540), 320);  // maps 544 wide: 272 is below the floor
  EXPECT_EQ(half.StageMaxImageSize(128, 96, -1), -1);     // the maps' limit, unchanged
  EXPECT_EQ(half.StageMaxImageSize(128, 96, 100), 100);
  EXPECT_EQ(NetworkImageSize(640, 480, half.StageMaxImageSize(640, 480, -1)), cv::Size(320, 240));
}

TEST(WorkingResolution, MayReduceOnlyWithAShareBelowOneOrACap) {
  EXPECT_FALSE((WorkingResolution{1.0, -1, 320}).MayReduce());
  EXPECT_TRUE((WorkingResolution{0.5, -1, 320}).MayReduce());
  EXPECT_TRUE((WorkingResolution{1.0, 1280, 320}).MayReduce());
}

TEST(WorkingResolution, BadValuesAreRefusedWithTheOptionsName) {
  const auto message = [](const WorkingResolution& working) -> std::string {
    try {
      working.Check("--PlaneSweep.");
    } catch (const std::invalid_argument& error) {
      return error.what();
    }
    return "";
  };
  EXPECT_EQ(message({0.5, 1280, 320}), "");
  EXPECT_NE(message({0.0, -1, 320}).find("--PlaneSweep.working_scale must be in (0, 1]"), std::string::npos);
  EXPECT_NE(message({1.5, -1, 320}).find("--PlaneSweep.working_scale"), std::string::npos);
  EXPECT_NE(message({0.5, 200, 320}).find("--PlaneSweep.working_max_image_size must be -1 or >= "), std::string::npos);
  EXPECT_NE(message({0.5, -1, 10}).find("--PlaneSweep.working_min_image_size must be >= 64"), std::string::npos);
}

}  // namespace
}  // namespace mvs
