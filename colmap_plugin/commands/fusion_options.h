// SPDX-License-Identifier: BSD-3-Clause
// Command-line options shared by the geometric_filter and fusion commands (--GeometricFilter.*,
// --PhotometricFilter.*, --StereoFusion.*), with the libraries' defaults shown in --help.
#pragma once

#include "colmap_plugin/stereo/workspace_fusion.h"
#include "fusion_bridge/colmap_fusion.h"
#include "fusion_bridge/geometric_filter.h"

#include <boost/program_options.hpp>

#include <string>

namespace mvs {

struct FilterCommandOptions {
  GeometricFilterOptions filter;
  std::string min_confidence = "0.2,0.1";  // text form of filter.photometric.min_confidence (coarse, flow)
  std::string alternative_types;           // text form of filter.alternative_types ("none": empty), set by Add()
  bool allow_partial = false;  // --allow_partial (geometric_filter, fusion): go on when some views lack maps

  void Add(boost::program_options::options_description* options);
  // Parses the text options into `filter` and checks everything; errors name `command`.
  void Finish(const std::string& command);
};

void AddStereoFusionOptions(boost::program_options::options_description* options, StereoFusionOptions* fusion);

}  // namespace mvs
