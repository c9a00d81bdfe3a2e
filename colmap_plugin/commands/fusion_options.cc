// SPDX-License-Identifier: BSD-3-Clause
#include "colmap_plugin/commands/fusion_options.h"

#include "colmap_plugin/commands/command.h"
#include "colmap_plugin/formats/option_values.h"

#include <filesystem>
#include <iomanip>
#include <iostream>
#include <sstream>

namespace mvs {

namespace po = boost::program_options;

void FilterCommandOptions::Add(po::options_description* options) {
  GeometricFilterOptions& f = filter;
  alternative_types.clear();
  for (const std::string& type : f.alternative_types)
    alternative_types += (alternative_types.empty() ? "" : ",") + type;
  if (alternative_types.empty()) alternative_types = "none";
  // clang-format off
  options->add_options()
      ("GeometricFilter.max_reprojection_error",
       DoubleValue(&f.consistency.max_reprojection_error),
       "forward-backward reprojection error in depth-map pixels for a source view to agree")
      ("GeometricFilter.max_relative_depth_error",
       DoubleValue(&f.consistency.max_relative_depth_error),
       "relative depth error |d_back - d| / d for a source view to agree")
      ("GeometricFilter.candidates_max_relative_depth_error",
       DoubleValue(&f.consistency.candidates_max_relative_depth_error),
       "instead of max_relative_depth_error for a view with further candidate depths (alternative_types: the "
       "network's sweeps), where a loose check lets chance agreements through")
      ("GeometricFilter.min_num_consistent",
       po::value<int>(&f.consistency.min_num_consistent)->default_value(f.consistency.min_num_consistent),
       "source views that must agree to keep a pixel (COLMAP's filter_min_num_consistent; views with many_sources "
       "or more take many_sources_min_num_consistent where that is larger: set both to 0 to keep every depth)")
      ("GeometricFilter.many_sources", po::value<int>(&f.consistency.many_sources)->default_value(f.consistency.many_sources),
       "views checked against at least this many sources need many_sources_min_num_consistent")
      ("GeometricFilter.many_sources_min_num_consistent",
       po::value<int>(&f.consistency.many_sources_min_num_consistent)
           ->default_value(f.consistency.many_sources_min_num_consistent),
       "source views that must agree to keep a pixel of a view with many sources (when more than "
       "min_num_consistent)")
      ("GeometricFilter.break_ties_by_disagreement",
       po::value<bool>(&f.consistency.break_ties_by_disagreement)
           ->default_value(f.consistency.break_ties_by_disagreement),
       "between candidate depths as many sources agree with, take the one they disagree with least (0: the "
       "earliest of input, alternative_types)")
      ("GeometricFilter.max_num_source_views",
       po::value<int>(&f.max_num_source_views)->default_value(f.max_num_source_views),
       "check at most this many sources of patch-match.cfg per view (-1 = all)")
      ("GeometricFilter.alternative_types",
       po::value<std::string>(&alternative_types)->default_value(alternative_types),
       "comma-separated further candidate maps (stereo/depth_maps/<name>.<type>.bin, where they exist): each pixel "
       "takes the candidate most sources agree with (none: the input depth only)")
      ("GeometricFilter.num_threads", po::value<int>(&f.num_threads)->default_value(f.num_threads),
       "threads (-1 = all cores)")
      ("PhotometricFilter.enable", po::value<bool>(&f.use_photometric_filter)->default_value(f.use_photometric_filter),
       "drop low-confidence pixels where stereo/confidence_maps/<name>.bin exists")
      ("PhotometricFilter.min_confidence", po::value<std::string>(&min_confidence)->default_value(min_confidence),
       "minimum confidence, one value or one per channel (e.g. 0.2,0.1)")
      ("NormalMap.recompute", po::value<bool>(&f.recompute_normals)->default_value(f.recompute_normals),
       "compute the input normal maps from depth even where they exist")
      ("NormalMap.window_radius", po::value<int>(&f.normals.window_radius)->default_value(f.normals.window_radius),
       "normals are plane fits over (2 r + 1)^2 pixels; larger averages more depth noise")
      ("NormalMap.window_step", po::value<int>(&f.normals.window_step)->default_value(f.normals.window_step),
       "every window_step-th row and column of the window enters the fit (wide windows at less cost)")
      ("NormalMap.max_relative_depth_difference",
       DoubleValue(&f.normals.max_relative_depth_difference),
       "neighbours beyond this relative depth jump are not used for normals");
  // clang-format on
}

void FilterCommandOptions::Finish(const std::string& command) {
  filter.alternative_types.clear();
  if (alternative_types != "none") {
    filter.alternative_types = ParseNameList(alternative_types, command, "--GeometricFilter.alternative_types");
  }
  filter.photometric.min_confidence = ParseConfidenceThresholds(min_confidence);
  filter.Check();
}

void AddStereoFusionOptions(po::options_description* options, StereoFusionOptions* o) {
  // clang-format off
  options->add_options()
      ("colmap_path", po::value<std::string>(&o->colmap_path)->default_value(o->colmap_path),
       "the colmap executable (a path, or a name on PATH)")
      ("StereoFusion.min_num_pixels", po::value<int>(&o->min_num_pixels)->default_value(o->min_num_pixels),
       "pixels (views) a fused point needs; COLMAP's 5 fuses nothing from 3 views")
      ("StereoFusion.max_num_pixels", po::value<int>(&o->max_num_pixels)->default_value(o->max_num_pixels), "")
      ("StereoFusion.max_traversal_depth",
       po::value<int>(&o->max_traversal_depth)->default_value(o->max_traversal_depth), "")
      ("StereoFusion.max_reproj_error", DoubleValue(&o->max_reproj_error),
       "pixels")
      ("StereoFusion.max_depth_error", DoubleValue(&o->max_depth_error),
       "relative")
      ("StereoFusion.max_normal_error", DoubleValue(&o->max_normal_error),
       "degrees")
      ("StereoFusion.check_num_images", po::value<int>(&o->check_num_images)->default_value(o->check_num_images), "")
      ("StereoFusion.max_image_size", po::value<int>(&o->max_image_size)->default_value(o->max_image_size), "")
      ("StereoFusion.num_threads", po::value<int>(&o->num_threads)->default_value(o->num_threads), "")
      ("StereoFusion.mask_path", po::value<std::string>(&o->mask_path)->default_value(o->mask_path), "");
  // clang-format on
}

}  // namespace mvs
