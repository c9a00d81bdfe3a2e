// SPDX-License-Identifier: BSD-3-Clause
// Command-line form of StereoOptions (--PatchMatchStereo.* as COLMAP names them, --PointMVSNet.*, the view
// selection and the filters), shared by the patch_match_stereo, dense and batch commands.
#pragma once

#include "colmap_plugin/commands/command.h"
#include "colmap_plugin/commands/fusion_options.h"
#include "colmap_plugin/stereo/stereo_runner.h"

#include <boost/program_options.hpp>

#include <map>
#include <string>
#include <vector>

namespace mvs {

struct StereoCommandOptions {
  StereoOptions stereo;
  FilterCommandOptions filter;
  std::string image_names;                // comma-separated
  std::string extra_sweep_window_shares;  // comma-separated numbers
  std::string preset = "default";         // a name of Presets()
  std::string adapt_modules;              // comma-separated module names
  std::string shard = "0/1";
  // COLMAP's filter_min_num_consistent, when given (-1: GeometricFilter.min_num_consistent decides).
  int colmap_min_num_consistent = -1;
  // COLMAP's PatchMatch parameters that have no counterpart here, by option name: accepted so that scripts
  // written for `colmap patch_match_stereo` run, and each one given is named in one line.
  std::map<std::string, std::string> colmap_only_values;

  StereoCommandOptions();
  // `with_workspace` = false for batch, which sets the workspace per scene.
  void Add(boost::program_options::options_description* options, bool with_workspace = true);
  // Parses the text forms, copies the filter options in and checks everything; errors name `command`.
  void Finish(const std::string& command);
  // --PatchMatchStereo.preset: named starting points (default, fast), for ParseCommandOptions.
  static const OptionPresets& Presets();
  // The names of COLMAP 3.8's --PatchMatchStereo.* options accepted without effect.
  static const std::vector<std::string>& ColmapOnlyOptionNames();
};

}  // namespace mvs
