// SPDX-License-Identifier: BSD-3-Clause
// A method that only the tests register (fronto_parallel_method.cc) runs through patch_match_stereo's library and
// the geometric filter like the shipped ones: maps for every view, its name in each view's record, filtered maps
// close to the ground truth, fusion.cfg; and its own options, declared in its file, reach the command line.
#include "colmap_plugin/commands/command.h"
#include "colmap_plugin/formats/map_record.h"
#include "pointmvsnet/methods/depth_method.h"
#include "tests/e2e/stereo_command_fixture.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace mvs {
namespace {

namespace fs = std::filesystem;

TEST_F(StereoCommand, AMethodOfOneNewFileRunsThroughTheStereoPipelineAndTheFilter) {
  ASSERT_TRUE(IsDepthMethod("fronto_parallel_sweep"));
  // Views 15 degrees apart, so that a fronto-parallel sweep without windows' slant finds the surface.
  SyntheticWorkspaceOptions narrow;
  narrow.ring_arc_deg = 60;
  const std::string workspace_path = MakeSyntheticWorkspace(*root_ / "third_method", narrow);
  StereoOptions options = SmallStereo(workspace_path, "");
  options.method = "fronto_parallel_sweep";
  options.sweep_candidate = false;  // the filter sees this method's maps alone
  const StereoReport report = RunStereo(options);
  ASSERT_EQ(report.Count(StereoViewReport::Status::kDone), 5u);
  EXPECT_TRUE(report.geometric_filter_ran) << report.geometric_filter_error;
  const Workspace workspace(workspace_path);
  std::vector<double> errors;
  for (const View& view : workspace.views()) {
    const std::string record = ReadFileBytes(MapRecordPath(workspace, view.name));
    EXPECT_NE(record.find("method=fronto_parallel_sweep\n"), std::string::npos) << record;
    const MatFile depth = ReadMatFile(workspace.DepthMapPath(view.name, "geometric"), 1);
    const MatFile truth = ReadGroundTruthDepth(workspace, view.name);
    ASSERT_EQ(depth.width(), truth.width());
    for (int r = 0; r < depth.height(); ++r)
      for (int c = 0; c < depth.width(); ++c)
        if (depth.at(r, c) > 0 && truth.at(r, c) > 0)
          errors.push_back(std::abs(depth.at(r, c) - truth.at(r, c)) / truth.at(r, c));
  }
  EXPECT_EQ(ReadFusionConfig(workspace.FusionConfigPath()).size(), 5u);
  // The filter keeps what the sources agree on: a real share of the views, mostly within 5 % of the truth.
  ASSERT_GT(errors.size(), 500u);
  std::nth_element(errors.begin(), errors.begin() + errors.size() / 2, errors.end());
  EXPECT_LT(errors[errors.size() / 2], 0.05);
}

// The product's patch_match_stereo, in this process (which registers the test method), on `arguments`.
int RunPatchMatchStereoCommand(std::vector<std::string> arguments) {
  arguments.insert(arguments.begin(), "patch_match_stereo");
  std::vector<char*> argv;
  for (std::string& argument : arguments) argv.push_back(argument.data());
  return CommandRegistry().at("patch_match_stereo").run(static_cast<int>(argv.size()), argv.data());
}

// The method's own options, declared in its file alone, are patch_match_stereo's (with their defaults in --help),
// reach the method, and are in each view's record: a resumed run keeps the maps of the same values and recomputes
// those of another; a bad value stops the run naming the option.
TEST_F(StereoCommand, AMethodsOwnOptionsReachTheCommandLineTheMethodAndTheRecord) {
  ::testing::internal::CaptureStdout();
  EXPECT_EQ(RunPatchMatchStereoCommand({"--help"}), 0);
  const std::string help = ::testing::internal::GetCapturedStdout();
  EXPECT_NE(help.find("Method fronto_parallel_sweep (--FrontoParallelSweep.*)"), std::string::npos) << help;
  EXPECT_NE(help.find("--FrontoParallelSweep.num_planes arg (=48)"), std::string::npos);
  EXPECT_NE(help.find("--FrontoParallelSweep.box_size arg (=7)"), std::string::npos);

  SyntheticWorkspaceOptions narrow;
  narrow.ring_arc_deg = 60;
  const std::string workspace_path = MakeSyntheticWorkspace(*root_ / "third_method_options", narrow);
  const std::vector<std::string> common = {"--workspace_path",
                                           workspace_path,
                                           "--PatchMatchStereo.method",
                                           "fronto_parallel_sweep",
                                           "--PatchMatchStereo.sweep_candidate",
                                           "0",
                                           "--PointMVSNet.num_source_views",
                                           "2",
                                           "--PatchMatchStereo.geom_consistency",
                                           "0"};
  auto run = [&](const std::string& num_planes, std::string* log = nullptr) {
    std::vector<std::string> arguments = common;
    arguments.insert(arguments.end(), {"--FrontoParallelSweep.num_planes", num_planes});
    ::testing::internal::CaptureStdout();
    int code = -1;
    try {
      code = RunPatchMatchStereoCommand(arguments);
    } catch (...) {
      ::testing::internal::GetCapturedStdout();
      throw;
    }
    const std::string printed = ::testing::internal::GetCapturedStdout();
    if (log) *log = printed;
    return code;
  };
  std::string log;
  ASSERT_EQ(run("24", &log), 0) << log;
  EXPECT_NE(log.find("24 planes, 7x7 boxes"), std::string::npos) << log;
  const Workspace workspace(workspace_path);
  const std::string first_view = workspace.view(0).name;
  const std::string record = ReadFileBytes(MapRecordPath(workspace, first_view));
  EXPECT_NE(record.find("FrontoParallelSweep.num_planes=24\n"), std::string::npos) << record;
  EXPECT_NE(record.find("FrontoParallelSweep.box_size=7\n"), std::string::npos) << record;
  const std::map<std::string, std::string> maps_24 = MapBytes(workspace_path);
  ASSERT_FALSE(maps_24.empty());

  // The same values: every view is up to date, its maps untouched.
  const auto written = fs::last_write_time(workspace.DepthMapPath(first_view, "photometric"));
  ASSERT_EQ(run("24", &log), 0) << log;
  EXPECT_EQ(fs::last_write_time(workspace.DepthMapPath(first_view, "photometric")), written);
  EXPECT_EQ(MapBytes(workspace_path), maps_24);
  // Another value: recomputed, with the new value in the record.
  ASSERT_EQ(run("12", &log), 0) << log;
  EXPECT_NE(ReadFileBytes(MapRecordPath(workspace, first_view)).find("FrontoParallelSweep.num_planes=12\n"),
            std::string::npos);
  EXPECT_NE(MapBytes(workspace_path), maps_24);

  // A bad value stops the run, naming the option.
  try {
    run("1");
    ADD_FAILURE() << "num_planes 1 ran";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("--FrontoParallelSweep.num_planes"), std::string::npos) << error.what();
  }
}

}  // namespace
}  // namespace mvs
