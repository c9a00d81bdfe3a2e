// SPDX-License-Identifier: BSD-3-Clause
// colmap_pointmvsnet patch_match_stereo: the drop-in for `colmap patch_match_stereo` (which needs CUDA).
#include "colmap_plugin/commands/command.h"
#include "colmap_plugin/commands/stereo_options.h"

namespace mvs {
namespace {

constexpr const char* kSummary =
    "Point-MVSNet depth, normal and confidence maps into stereo/, then the geometric filter "
    "(drop-in for `colmap patch_match_stereo`)";

int RunPatchMatchStereo(int argc, char** argv) {
  boost::program_options::options_description options("Options");
  StereoCommandOptions stereo;
  stereo.Add(&options);
  if (!ParseCommandOptions("patch_match_stereo", kSummary, options, argc, argv, &StereoCommandOptions::Presets())) {
    return 0;
  }
  stereo.Finish("patch_match_stereo");
  const StereoReport report = RunStereo(stereo.stereo);
  PrintStereoReport(report);
  return report.ExitCode();
}

}  // namespace

MVS_REGISTER_COMMAND("patch_match_stereo", RunPatchMatchStereo, kSummary);

}  // namespace mvs
