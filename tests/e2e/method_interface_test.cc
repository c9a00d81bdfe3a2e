// SPDX-License-Identifier: BSD-3-Clause
// A method that only the tests register (fronto_parallel_method.cc) runs through patch_match_stereo's library and
// the geometric filter like the shipped ones: maps for every view, its name in each view's record, filtered maps
// close to the ground truth, fusion.cfg.
#include "colmap_plugin/formats/map_record.h"
#include "pointmvsnet/methods/depth_method.h"
#include "tests/e2e/stereo_command_fixture.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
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

}  // namespace
}  // namespace mvs
