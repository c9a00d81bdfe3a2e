// SPDX-License-Identifier: BSD-3-Clause
// colmap_pointmvsnet_research compare_fused: its options, then RunFusedComparison (fused_comparison.h).
#include "colmap_plugin/commands/command.h"
#include "colmap_plugin/formats/option_values.h"
#include "colmap_plugin/stereo/shipped_files.h"
#include "pointmvsnet/research/commands/fused_comparison.h"
#include "pointmvsnet/research/scratch_workspace.h"

#include <iostream>
#include <string>
#include <vector>

namespace mvs {
namespace {

constexpr const char* kSummary =
    "the real validation: TUM RGB-D scenes through COLMAP SfM, each method and COLMAP fusion, scored against the "
    "Kinect surface; markdown tables";

int RunCompareFused(int argc, char** argv) {
  namespace po = boost::program_options;
  FusedComparisonOptions o;
  o.data_path = DefaultTumPairsPath();
  o.weights_path = ShippedWeightsPath();
  std::string scenes, thresholds = "0.02,0.05,0.1", defaults_options, stereo_options;
  std::string defaults_name = "defaults";
  std::vector<std::string> variants;
  bool plane_sweep = true;
  po::options_description options("Options");
  // clang-format off
  options.add_options()
      ("input_path", po::value<std::string>(&o.data_path)->default_value(o.data_path),
       "the real two-view samples with ground truth (tum-rgbd-pairs); their scenes of 3+ frames are compared")
      ("output_path", po::value<std::string>(&o.output_path)->required(),
       "folder to write (replaced): one folder per scene, summary_table.md, fused_real_table.md, pixel_real_table.md")
      ("PointMVSNet.weights_path", po::value<std::string>(&o.weights_path)->default_value(o.weights_path),
       "the network's weights for every method that does not name its own")
      ("colmap_path", po::value<std::string>(&o.colmap_path)->default_value(o.colmap_path),
       "COLMAP's executable (SfM and stereo_fusion)")
      ("Comparison.scenes", po::value<std::string>(&scenes)->default_value(scenes),
       "comma-separated scene indices (export_real_scene's); empty: every scene")
      ("Comparison.thresholds", po::value<std::string>(&thresholds)->default_value(thresholds),
       "comma-separated distances in metres for precision, recall and F")
      ("Comparison.defaults_name", po::value<std::string>(&defaults_name)->default_value(defaults_name),
       "the first row set's name: patch_match_stereo with Comparison.defaults_options")
      ("Comparison.defaults_options", po::value<std::string>(&defaults_options)->default_value(defaults_options),
       "patch_match_stereo options of the first row set (space-separated; empty: its defaults)")
      ("Comparison.variant", po::value<std::vector<std::string>>(&variants)->composing(),
       "a further row set, 'name|options' (patch_match_stereo options, space-separated); repeatable, in table order")
      ("Comparison.without_network", po::value<bool>(&o.without_network)->default_value(o.without_network),
       "a row set of the first row set's maps with the network's map removed (the first sweep's in its place, the other "
       "sweeps as candidates), re-filtered: what the sweeps and the per-pixel choice reach without the network")
      ("Comparison.plane_sweep", po::value<bool>(&plane_sweep)->default_value(plane_sweep),
       "the last row set: one plane sweep (--PatchMatchStereo.method plane_sweep), the classical baseline")
      ("Comparison.stereo_options", po::value<std::string>(&stereo_options)->default_value(stereo_options),
       "patch_match_stereo options added to every row set (space-separated, e.g. filter settings)")
      ("RealScene.register_poses", po::value<bool>(&o.register_poses)->default_value(o.register_poses),
       "register each scene's frames to each other through their ground-truth depth first: TUM's poses are off by a "
       "few pixels, which the comparison would measure instead of the stereo");
  // clang-format on
  if (!ParseCommandOptions("compare_fused", kSummary, options, argc, argv)) return 0;
  for (const double index : ParseNumberList(scenes, "compare_fused", "--Comparison.scenes")) {
    o.scenes.push_back(static_cast<int>(index));
  }
  o.thresholds = ParseNumberList(thresholds, "compare_fused", "--Comparison.thresholds");
  o.stereo_options = OptionWords(stereo_options);
  o.methods.push_back(ComparisonMethod{defaults_name, OptionWords(defaults_options)});
  for (const std::string& variant : variants) {
    const size_t bar = variant.find('|');
    if (bar == std::string::npos || bar == 0) {
      throw std::invalid_argument("compare_fused: --Comparison.variant must be 'name|options', got '" + variant + "'");
    }
    o.methods.push_back(ComparisonMethod{variant.substr(0, bar), OptionWords(variant.substr(bar + 1))});
  }
  if (plane_sweep)
    o.methods.push_back(ComparisonMethod{"plane sweep NCC", {"--PatchMatchStereo.method", "plane_sweep"}});
  const std::string tables = RunFusedComparison(o);
  std::cout << "\nData " << o.data_path << "; thresholds (m): " << thresholds
            << "; ground truth: the Kinect depth of every view fused by COLMAP.\n\n"
            << tables;
  return 0;
}

}  // namespace

MVS_REGISTER_COMMAND("compare_fused", RunCompareFused, kSummary);

}  // namespace mvs
