// SPDX-License-Identifier: BSD-3-Clause
// compare_fused end to end: two-view samples with exact ground truth (a rendered facade written as the real sets
// are) through the real COLMAP SfM and fusion, the defaults and one plane sweep in process, and the tables.
#include "colmap_plugin/commands/testing/run_command.h"
#include "colmap_plugin/formats/testing/temp_dir.h"
#include "pointmvsnet/training/testing/real_sample_folder.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

namespace mvs {
namespace {

namespace fs = std::filesystem;

std::string ReadText(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// The cell `column` (from 0, the first after the leading '|') of the summary row of `method`.
std::string SummaryCell(const std::string& table, const std::string& method, int column) {
  std::istringstream lines(table);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("| " + method + " |", 0) != 0) continue;
    std::istringstream cells(line.substr(2));
    std::string cell;
    for (int i = 0; i <= column; ++i) std::getline(cells, cell, '|');
    return cell.substr(1, cell.size() - 2);
  }
  return "no row " + method;
}

class CompareFusedTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const TrainingSample sample = RenderedFacadeSample(320, 240, 3, 11);
    WriteRealSampleFolder(root() + "/rgbd_000", sample, 0, 1);
    WriteRealSampleFolder(root() + "/rgbd_001", sample, 1, 2);  // frame 1 again: one scene of three frames
  }
  static TempDir& dir() {
    static TempDir dir;
    return dir;
  }
  static std::string root() { return dir() / "pairs"; }
  const std::string out_ = dir() / "comparison";
};

TEST_F(CompareFusedTest, TheDefaultsAndThePlaneSweepAreScoredOnTheSceneAndTabled) {
  ::testing::internal::CaptureStdout();
  const int status = RunCommand({"compare_fused", "--input_path", root(), "--output_path", out_,
                                 "--Comparison.thresholds", "0.1,0.3", "--RealScene.register_poses", "0"});
  const std::string printed = ::testing::internal::GetCapturedStdout();
  ASSERT_EQ(status, 0) << printed;
  const std::string summary = ReadText(fs::path(out_) / "summary_table.md");
  const std::string fused = ReadText(fs::path(out_) / "fused_real_table.md");
  const std::string pixels = ReadText(fs::path(out_) / "pixel_real_table.md");
  // What is printed is what is written.
  EXPECT_NE(printed.find(summary), std::string::npos) << printed;
  EXPECT_NE(printed.find(fused), std::string::npos);
  EXPECT_NE(printed.find(pixels), std::string::npos);
  EXPECT_EQ(summary.substr(0, summary.find('\n')),
            "| pooled over the scenes | scenes | F @ 10 cm | F @ 30 cm | ground-truth pixels within 2 %: own map | "
            "filtered map | stereo s / view |");
  for (const std::string method : {"defaults", "plane sweep NCC"}) {
    EXPECT_EQ(SummaryCell(summary, method, 1), "1 of 1") << summary;
    // Exact ground truth, 10 m deep: at 30 cm (3 % of the depth) nearly all of either cloud is right.
    const double f = std::stod(SummaryCell(summary, method, 3));
    EXPECT_GT(f, 90.0) << method << "\n" << summary;
    EXPECT_LE(f, 100.0);
    EXPECT_NE(fused.find("| " + method + " | 0 rgbd_000+rgbd_001 | 3 | "), std::string::npos) << fused;
    EXPECT_NE(pixels.find("| " + method + " | geometric (fused) (1 scenes) |"), std::string::npos) << pixels;
  }
  EXPECT_TRUE(fs::exists(fs::path(out_) / "scene_0" / "gt" / "fused.ply"));
  EXPECT_TRUE(fs::exists(fs::path(out_) / "scene_0" / "defaults" / "fused.ply"));
}

TEST_F(CompareFusedTest, BadScenesAndVariantsAreRefusedBeforeAnyWork) {
  const std::string out = dir() / "refused";
  EXPECT_THROW(RunCommand({"compare_fused", "--input_path", root(), "--output_path", out, "--Comparison.scenes", "4"}),
               std::invalid_argument);
  EXPECT_THROW(RunCommand({"compare_fused", "--input_path", root(), "--output_path", out, "--Comparison.variant",
                           "no bar here"}),
               std::invalid_argument);
  EXPECT_THROW(RunCommand({"compare_fused", "--input_path", root(), "--output_path", out, "--Comparison.variant",
                           "plane sweep NCC|--PatchMatchStereo.preset fast"}),
               std::invalid_argument);  // the baseline's name twice
  EXPECT_THROW(RunCommand({"compare_fused", "--input_path", dir() / "nowhere", "--output_path", out}),
               std::invalid_argument);
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace mvs
