// Command-line form of StereoOptions (--PatchMatchStereo.* as COLMAP names them, --PointMVSNet.*, the view
// selection and the filters), shared by the patch_match_stereo, dense and batch commands.
#pragma once

#include "colmap_plugin/commands/fusion_options.h"
#include "colmap_plugin/commands/stereo_runner.h"

#include <boost/program_options.hpp>

namespace mvs {

struct StereoCommandOptions {
  StereoOptions stereo;
  FilterCommandOptions filter;
  std::string image_names;  // comma-separated
  std::string shard = "0/1";

  StereoCommandOptions();
  // `with_workspace` = false for batch, which sets the workspace per scene.
  void Add(boost::program_options::options_description* options, bool with_workspace = true);
  void Finish();  // parses the text forms, copies the filter options in and checks everything
};

}  // namespace mvs
