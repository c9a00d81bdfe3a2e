// SPDX-License-Identifier: BSD-3-Clause
#include "pointmvsnet/research/fused_comparison_table.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace mvs {
namespace {

// Two scenes of one method and a failed scene; figures chosen so that the pooled and the mean rows differ.
std::vector<FusedRow> Rows() {
  FusedRow a{"defaults", 0, "desk", 3, "ok", 100, 200, 6.0, {{true, 80, 50, 61.5}}};
  FusedRow b{"defaults", 1, "room", 4, "ok", 300, 200, 12.0, {{true, 40, 30, 34.3}}};
  FusedRow failed{"defaults", 2, "wall", 5, "failed: SfM"};
  FusedRow sweep{"plane sweep", 0, "desk", 3, "ok", 0, 200, 3.0, {{false, 0, 0, 0}}};
  return {a, b, failed, sweep};
}

TEST(FusedComparisonTable, PoolsByPointsAndAveragesPerSceneAndListsFailures) {
  const std::string table = FusedTable(Rows(), {"defaults", "plane sweep"}, {0.02});
  const std::string expected =
      "| method | scene | views | fused points | P @ 0.02 m | R @ 0.02 m | F @ 0.02 m | stereo s / view |\n"
      "|---|---|---:|---:|---:|---:|---:|---:|\n"
      "| defaults | 0 desk | 3 | 100 | 80.0 % | 50.0 % | 61.5 % | 2.00 |\n"
      "| defaults | 1 room | 4 | 300 | 40.0 % | 30.0 % | 34.3 % | 3.00 |\n"
      "| defaults | 2 wall | 5 | failed: SfM | | | | |\n"
      // precision (80*100 + 40*300) / 400 = 50, recall (50*200 + 30*200) / 400 = 40, F 2*50*40/90 = 44.4
      "| defaults | **pooled** (2 of 3 scenes) | 7 | 400 | 50.0 % | 40.0 % | 44.4 % | 2.57 |\n"
      "| defaults | **mean** (2 of 3 scenes) | 3.5 | 200 | 60.0 % | 40.0 % | 47.9 % | 2.50 |\n"
      // an empty cloud has no precision and recalls nothing
      "| plane sweep | 0 desk | 3 | 0 | - | 0.0 % | 0.0 % | 1.00 |\n"
      "| plane sweep | **pooled** (1 of 1 scenes) | 3 | 0 | 0.0 % | 0.0 % | 0.0 % | 1.00 |\n"
      "| plane sweep | **mean** (1 of 1 scenes) | 3.0 | 0 | - | 0.0 % | 0.0 % | 1.00 |\n";
  EXPECT_EQ(table, expected);
}

TEST(FusedComparisonTable, AMethodWithoutASuccessfulSceneSaysSo) {
  const std::string table = FusedTable({FusedRow{"network", 4, "desk", 3, "failed: stereo"}}, {"network"}, {0.02, 0.1});
  EXPECT_NE(table.find("| network | pooled (0 of 1 scenes) | | no scene succeeded | | | | | | | |\n"),
            std::string::npos)
      << table;
  EXPECT_NE(table.find("| P @ 0.1 m |"), std::string::npos) << table;
}

TEST(FusedComparisonTable, PixelsPoolPerMethodAndMapInOrderOfAppearance) {
  const std::vector<PixelRow> pixels = {
      {"defaults", "geometric (fused)", 0, 1000, 500, {100, 250, 400}},
      {"plane sweep", "photometric", 0, 1000, 800, {80, 160, 400}},
      {"defaults", "geometric (fused)", 1, 1000, 300, {50, 150, 200}},
  };
  const std::string expected =
      "| method | map | completeness | within 1 % | within 2 % | within 5 % | ground truth within 2 % |\n"
      "|---|---|---:|---:|---:|---:|---:|\n"
      // 800 of 2000 pixels predicted; 150 / 800, 400 / 800, 600 / 800 within; 400 of 2000 ground-truth pixels
      "| defaults | geometric (fused) (2 scenes) | 0.400 | 0.188 | 0.500 | 0.750 | 0.200 |\n"
      "| plane sweep | photometric (1 scenes) | 0.800 | 0.100 | 0.200 | 0.500 | 0.160 |\n";
  EXPECT_EQ(PixelTable(pixels), expected);
}

TEST(FusedComparisonTable, TheSummaryHasThePooledFAndTheOwnAndFilteredMapsPixels) {
  const std::vector<PixelRow> pixels = {
      {"defaults", "geometric (fused)", 0, 1000, 500, {100, 250, 400}},
      {"defaults", "chosen per pixel (unfiltered)", 0, 1000, 900, {100, 800, 900}},  // neither its own nor fused
      {"defaults", "refined (photometric)", 0, 1000, 900, {100, 300, 900}},
      {"plane sweep", "photometric", 0, 1000, 800, {80, 160, 400}},
  };
  const std::string expected =
      "| pooled over the scenes | scenes | F @ 2 cm | ground-truth pixels within 2 %: own map | filtered map | stereo "
      "s "
      "/ view |\n"
      "|---|---:|---:|---:|---:|---:|\n"
      "| defaults | 2 of 3 | 44.4 % | 0.300 | 0.250 | 2.57 |\n"
      "| plane sweep | 1 of 1 | 0.0 % | 0.160 | - | 1.00 |\n"
      "| network | 0 of 0 | - | - | - |  |\n";
  EXPECT_EQ(SummaryTable(Rows(), pixels, {"defaults", "plane sweep", "network"}, {0.02}), expected);
}

TEST(FusedComparisonTable, FScoreOfNothingIsZero) {
  EXPECT_DOUBLE_EQ(FScore(0, 0), 0);
  EXPECT_DOUBLE_EQ(FScore(50, 50), 50);
}

}  // namespace
}  // namespace mvs
