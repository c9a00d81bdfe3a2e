// SPDX-License-Identifier: BSD-3-Clause
#include "pointmvsnet/research/stereo_benchmark.h"

#include "colmap_plugin/formats/testing/temp_dir.h"
#include "colmap_plugin/formats/workspace.h"
#include "fusion_bridge/testing/plane_scene.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

namespace mvs {
namespace {

namespace fs = std::filesystem;

TEST(StereoBenchmarkTable, MediansPeaksAndRatiosAgainstTheFirstAndThePeer) {
  StereoBenchmarkOptions o;
  o.configs = {{"default", {}}, {"fast", {"--PatchMatchStereo.preset", "fast"}}};
  o.repeats = 3;
  o.peer_name = "PatchmatchNet";
  o.peer_seconds_per_view = 2.0;
  o.peer_rss_mb = 800;
  o.scene_views = 300;
  const std::vector<BenchmarkRun> runs = {{"default", 1, 40, 700}, {"fast", 1, 12, 250},    {"default", 2, 50, 790},
                                          {"fast", 2, 10, 280},    {"default", 3, 44, 760}, {"fast", 3, 11, 260}};
  const std::string expected =
      "Whole `patch_match_stereo`, 10 views (maps 544x408), median of 3 interleaved runs:\n\n"
      "| configuration | wall times | median s / view | peak RSS (max) | time / default | RSS / default | time / "
      "PatchmatchNet (2 s) | RSS / PatchmatchNet (800 MB) | 300 views |\n"
      "|---|---|---:|---:|---:|---:|---:|---:|---:|\n"
      // medians 44 and 11 s over 10 views; peaks 790 and 280 MB
      "| default | 40.0 s, 50.0 s, 44.0 s | 4.40 | 790 MB | 1.00 | 1.00 | 2.20 | 0.99 | 22.0 min |\n"
      "| fast | 12.0 s, 10.0 s, 11.0 s | 1.10 | 280 MB | 0.25 | 0.35 | 0.55 | 0.35 | 5.5 min |\n";
  EXPECT_EQ(StereoBenchmarkTable(runs, o, 10, "544x408"), expected);
}

class StereoBenchmarkRun : public ::testing::Test {
 protected:
  void SetUp() override {
    testing::PlaneSceneOptions scene;
    scene.width = 128;
    scene.height = 96;
    const SparseModel model = testing::WritePlaneWorkspace(workspace_, scene);
    std::vector<PatchMatchEntry> entries;
    for (const auto& [id, image] : model.images) entries.push_back(PatchMatchEntry{image.name});
    WritePatchMatchConfig(workspace_ + "/stereo/patch-match.cfg", entries);
    o_.workspace_path = workspace_;
    o_.output_path = dir_ / "benchmark";
    o_.binary_path = std::string(MVS_BINARY_ROOT) + "/colmap_plugin/commands/colmap_pointmvsnet";
    o_.repeats = 2;
    o_.configs = {
        {"sweep", {"--PatchMatchStereo.method", "plane_sweep"}},
        {"sweep, smaller", {"--PatchMatchStereo.method", "plane_sweep", "--PatchMatchStereo.max_image_size", "64"}}};
  }
  TempDir dir_;
  const std::string workspace_ = dir_ / "dense";
  StereoBenchmarkOptions o_;
};

// The real binary, twice per configuration, on a 3-view plane: each run measured by GNU time, the table of both.
TEST_F(StereoBenchmarkRun, RunsTheBinaryPerConfigurationAndTablesWhatGnuTimeMeasured) {
  if (!fs::exists(o_.time_path)) GTEST_SKIP() << o_.time_path << " is not installed (apt install time)";
  const std::string table = RunStereoBenchmark(o_);
  EXPECT_NE(table.find("3 views (maps 128x96), median of 2 interleaved runs"), std::string::npos) << table;
  EXPECT_NE(table.find("| sweep | "), std::string::npos) << table;
  EXPECT_NE(table.find("| 1.00 | 1.00 |\n"), std::string::npos) << table;  // the baseline against itself
  EXPECT_NE(table.find("| sweep, smaller | "), std::string::npos) << table;
  EXPECT_TRUE(fs::exists(o_.output_path + "/stereo_benchmark.md"));
  EXPECT_TRUE(fs::exists(o_.output_path + "/sweep, smaller_2.log"));
  EXPECT_FALSE(fs::exists(o_.output_path + "/run_0"));  // each run's maps removed
  // The given workspace untouched: its maps as written, no normal map added.
  EXPECT_EQ(std::distance(fs::directory_iterator(workspace_ + "/stereo/depth_maps"), fs::directory_iterator{}), 3);
  EXPECT_FALSE(fs::exists(workspace_ + "/stereo/normal_maps") && !fs::is_empty(workspace_ + "/stereo/normal_maps"));
}

TEST_F(StereoBenchmarkRun, AFailingRunNamesItsConfigurationAndLog) {
  if (!fs::exists(o_.time_path)) GTEST_SKIP() << o_.time_path << " is not installed (apt install time)";
  StereoBenchmarkOptions o = o_;
  o.configs.push_back({"misspelt", {"--PatchMatchStereo.methd", "plane_sweep"}});
  try {
    RunStereoBenchmark(o);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("'misspelt' failed"), std::string::npos) << error.what();
    EXPECT_NE(std::string(error.what()).find("misspelt_1.log"), std::string::npos) << error.what();
  }
  // A configuration runs its own build when it names one (here one that always fails).
  o = o_;
  o.configs.push_back({"another build", {"--PatchMatchStereo.method", "plane_sweep"}, "/bin/false"});
  try {
    RunStereoBenchmark(o);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("'another build' failed"), std::string::npos) << error.what();
  }
}

TEST_F(StereoBenchmarkRun, BadOptionsAreRefusedBeforeAnyRun) {
  StereoBenchmarkOptions o = o_;
  o.output_path = workspace_;
  EXPECT_THROW(RunStereoBenchmark(o), std::invalid_argument);  // would replace the workspace
  o = o_;
  o.configs.push_back(o.configs.front());
  EXPECT_THROW(RunStereoBenchmark(o), std::invalid_argument);  // a name twice
  o = o_;
  o.peer_seconds_per_view = 1.9;
  EXPECT_THROW(RunStereoBenchmark(o), std::invalid_argument);  // the peer's time without its memory
  o = o_;
  o.binary_path = dir_ / "nowhere";
  EXPECT_THROW(RunStereoBenchmark(o), std::invalid_argument);
  o = o_;
  o.configs.back().binary_path = dir_ / "nowhere";  // a configuration's own build
  EXPECT_THROW(RunStereoBenchmark(o), std::invalid_argument);
  EXPECT_FALSE(fs::exists(o_.output_path));
}

}  // namespace
}  // namespace mvs
