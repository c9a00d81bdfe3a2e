// SPDX-License-Identifier: BSD-3-Clause
#include "colmap_plugin/commands/stereo_options.h"

#include "colmap_plugin/commands/command.h"
#include "colmap_plugin/commands/refinement_options.h"
#include "colmap_plugin/formats/option_values.h"
#include "fusion_bridge/photometric_filter.h"
#include "pointmvsnet/methods/method_options_section.h"

#include <iostream>
#include <sstream>
#include <thread>

namespace mvs {

namespace po = boost::program_options;

StereoCommandOptions::StereoCommandOptions() {
  filter.min_confidence = "0.2,0.1";
  std::ostringstream shares;
  for (size_t i = 0; i < stereo.extra_sweep_window_shares.size(); ++i) {
    shares << (i ? "," : "") << stereo.extra_sweep_window_shares[i];
  }
  extra_sweep_window_shares = shares.str().empty() ? "none" : shares.str();
  for (size_t i = 0; i < stereo.adapt_modules.size(); ++i) adapt_modules += (i ? "," : "") + stereo.adapt_modules[i];
}

namespace {

// <section>.working_scale / working_max_image_size / working_min_image_size of one stage's WorkingResolution.
void AddWorkingResolutionOptions(const std::string& section, const std::string& scale_help, WorkingResolution* working,
                                 po::options_description* options) {
  // clang-format off
  options->add_options()
      ((section + ".working_scale").c_str(), DoubleValue(&working->scale),
       (scale_help + "; 1: at the maps' size").c_str())
      ((section + ".working_max_image_size").c_str(),
       po::value<int>(&working->max_image_size)->default_value(working->max_image_size),
       "and at most this longest side (-1: no limit)")
      ((section + ".working_min_image_size").c_str(),
       po::value<int>(&working->min_image_size)->default_value(working->min_image_size),
       "and at least this longest side (or the maps')");
  // clang-format on
}

}  // namespace

void StereoCommandOptions::Add(po::options_description* options, bool with_workspace) {
  StereoOptions& s = stereo;
  if (with_workspace) {
    // clang-format off
    options->add_options()("workspace_path", po::value<std::string>(&s.workspace_path)->required(),
                           "COLMAP dense workspace (from `colmap image_undistorter --output_type COLMAP`)");
    // clang-format on
  }
  // clang-format off
  options->add_options()
      ("workspace_format", po::value<std::string>(&s.workspace_format)->default_value(s.workspace_format),
       "COLMAP (the only format)")
      ("PatchMatchStereo.preset", po::value<std::string>(&preset)->default_value(preset),
       "default | quality | fast: a starting point for the options below, each of which still changes it when "
       "given. default: the network, its photometric refinement, three plane sweeps as further candidates and the "
       "geometric filter's per-pixel choice. quality: the same with the network's third PointFlow iteration, the "
       "refinement's first round over 24 steps a side and the adaptation on whole views (--PointMVSNet.num_iterations "
       "3 --PhotometricRefinement.steps_per_side 24 --PointMVSNet.adapt_crop_share 1). fast: the same three sweeps "
       "(one pass) and the choice without the network, over 48 planes (--PatchMatchStereo.method plane_sweep "
       "--PlaneSweep.extra_window_shares 0.014,0.048 --PlaneSweep.num_planes 48). Their time and quality: README.md, "
       "\"Presets\"")
      ("PatchMatchStereo.method", po::value<std::string>(&s.method)->default_value(s.method),
       "point_mvsnet | plane_sweep (classical NCC plane sweep over the same sources, depth range and number of "
       "planes; no weights)")
      ("PatchMatchStereo.max_image_size", po::value<int>(&s.max_image_size)->default_value(s.max_image_size),
       "longest side of the maps written, as COLMAP's (-1 = the image's size; the network and the sweeps may work "
       "smaller: --PointMVSNet.working_scale, --PlaneSweep.working_scale)")
      ("PatchMatchStereo.depth_min", po::value<double>(&s.depth_range.depth_min)->default_value(s.depth_range.depth_min),
       "depth range override (-1 = from the sparse points of each view)")
      ("PatchMatchStereo.depth_max", po::value<double>(&s.depth_range.depth_max)->default_value(s.depth_range.depth_max),
       "depth range override (-1 = from the sparse points of each view)")
      ("PatchMatchStereo.filter", po::value<bool>(&s.filter)->default_value(s.filter),
       "drop low-confidence pixels from the photometric maps (thresholds: PhotometricFilter.min_confidence; "
       "PhotometricFilter.enable 1 does the same)")
      ("PatchMatchStereo.geom_consistency", po::value<bool>(&s.geom_consistency)->default_value(s.geom_consistency),
       "write *.geometric.bin maps with the geometric consistency filter")
      ("PatchMatchStereo.allow_missing_files",
       po::value<bool>(&s.allow_missing_files)->default_value(s.allow_missing_files),
       "skip views whose image is missing and use the next best source in place of a missing one (0: a missing "
       "image a selected view needs stops the run before any work)")
      ("PatchMatchStereo.check_memory", po::value<bool>(&s.check_memory)->default_value(s.check_memory),
       "before any work, estimate the largest view's peak memory from the options and its size, and refuse the run "
       "when it cannot fit in the machine's available memory (the message gives both)")
      ("PatchMatchStereo.gpu_index", po::value<std::string>(&s.gpu_index)->default_value(s.gpu_index),
       "CUDA device of the network (the first of a comma list; -1 = the first device); without CUDA the CPU")
      ("PatchMatchStereo.filter_min_num_consistent",
       po::value<int>(&colmap_min_num_consistent)->default_value(colmap_min_num_consistent),
       "as GeometricFilter.min_num_consistent, which it overrides when given (-1 = not given)")
      ("PointMVSNet.weights_path", po::value<std::string>(&s.weights_path)->default_value(""),
       "network weights (empty = the shipped ones: share/colmap_pointmvsnet/weights/ beside an installed binary, "
       "else weights/ of the source tree)")
      ("PointMVSNet.coarse_max_image_size",
       po::value<int>(&s.coarse_max_image_size)->default_value(s.coarse_max_image_size),
       "longest side the coarse stage sees: larger images are decimated for it by powers of 2, the iterations "
       "still refine at full size (-1 = no limit)")
      ;
  AddWorkingResolutionOptions("PointMVSNet",
                              "the network works at this share of the maps' longest side, its maps upsampled to the "
                              "maps' size, where the photometric refinement works",
                              &s.network_working, options);
  options->add_options()
      ("PointMVSNet.num_source_views", po::value<int>(&s.num_source_views)->default_value(s.num_source_views),
       "source views per reference, best first by the MVSNet score")
      ("PointMVSNet.num_depth_planes", po::value<int>(&s.num_depth_planes)->default_value(s.num_depth_planes),
       "depth planes of the coarse cost volume (a multiple of 8)")
      ("PointMVSNet.drop_worst_sources",
       po::value<int>(&s.drop_worst_sources)->default_value(s.drop_worst_sources),
       "per sample, this many worst-matching sources are left out of the network's variance, as long as two remain "
       "(occluded sources; -1 = as the weights were trained)")
      ("PointMVSNet.num_iterations", po::value<int>(&s.num_iterations)->default_value(s.num_iterations),
       "PointFlow iterations: 0 or 1 give maps at 1/8 of the image, 2 at 1/4, 3 at 1/2, 4 at full size")
      ("PointMVSNet.flow_step_fractions", po::value<std::string>(&s.flow_step_fractions)->default_value(""),
       "depth steps of the iterations as fractions of the coarse interval, one per iteration (empty = the paper's "
       "test schedule 1,0.75,0.15,0.1 cut to num_iterations)")
      ("PointMVSNet.device", po::value<std::string>(&s.device)->default_value(s.device), "auto | cpu | cuda")
      ("PointMVSNet.num_threads", po::value<int>(&s.num_threads)->default_value(s.num_threads),
       "threads (-1 = all cores)")
      ("PointMVSNet.upsample_maps", po::value<bool>(&s.upsample_maps)->default_value(s.upsample_maps),
       "write the maps at the size of the images fed to the network (the last iteration's maps upsampled without "
       "mixing surfaces), not at the last iteration's resolution (half of it with 3 iterations)")
      ("PointMVSNet.fused_kernels", po::value<bool>(&s.fused_kernels)->default_value(s.fused_kernels),
       "the CPU's fused inference kernels; 0 runs the tensor path they replace (the same maps to rounding, about "
       "2x slower: for comparisons)")
      ("PointMVSNet.bfloat16", po::value<int>(&s.bfloat16)->default_value(s.bfloat16),
       "PointFlow's matrix products in bfloat16 (8 significant bits, summed in float32): 1, 0, or -1 = where the "
       "CPU has AVX512_BF16 (its products are then several times faster)")
      ("PointMVSNet.foveated", po::value<bool>(&s.foveated)->default_value(s.foveated),
       "refine only where the coarse confidence is low or the depth changes sharply")
      ("PointMVSNet.adapt_statistics", po::value<bool>(&s.adapt_statistics)->default_value(s.adapt_statistics),
       "before the first view, adapt the network's batch-norm statistics to this workspace's own images (forward "
       "passes over its views, no labels, parameters unchanged), saved as stereo/point_mvsnet.adapted.weights and "
       "reused by later runs and shards while the weights, views and schedule are the same")
      ("PointMVSNet.adapt_max_views", po::value<int>(&s.adapt_max_views)->default_value(s.adapt_max_views),
       "views the adaptation passes, spread evenly over the workspace (all when it has fewer)")
      ("PointMVSNet.adapt_crop_share", DoubleValue(&s.adapt_crop_share),
       "each adaptation pass sees a crop of its view of this share of the sides, at inference's scale (its cost "
       "grows with the pixels); 1 = the whole view")
      ("PointMVSNet.adapt_chunk_points",
       po::value<int64_t>(&s.adapt_chunk_points)->default_value(s.adapt_chunk_points),
       "points per PointFlow tile in the adaptation passes, each tile one update of the statistics (0 = the whole "
       "map as one tile: more memory)")
      ("PointMVSNet.adapt_modules", po::value<std::string>(&adapt_modules)->default_value(adapt_modules),
       "the network's parts whose statistics adapt, comma-separated: coarse_feature, flow_feature (the 2-D feature "
       "networks, which see the images: a pass of them alone is cheap), volume_unet, point_flow; all = every part "
       "(a pass costs about 2.5 network runs of its view, and 5.5 GB at 640x480)");
  // clang-format on
  AddPhotometricRefinementOptions(options, "PhotometricRefinement", &s.refinement);
  // clang-format off
  options->add_options()
      ("PhotometricRefinement.keep_unrefined",
       po::value<bool>(&s.keep_unrefined)->default_value(s.keep_unrefined),
       "also write the network's depth before the refinement (*.unrefined.bin), a further candidate of the "
       "geometric filter (worth it without the sweep candidate; beside it, it cost the real validation)")
      ("PatchMatchStereo.sweep_candidate",
       po::value<bool>(&s.sweep_candidate)->default_value(s.sweep_candidate),
       "with the network, also run the plane sweep on each view (*.sweep.bin); the "
       "geometric filter takes, per pixel, the candidate most source views agree with")
      ("PatchMatchStereo.sweep_candidate_num_planes",
       po::value<int>(&s.sweep_candidate_num_planes)->default_value(s.sweep_candidate_num_planes),
       "planes of the sweep candidates (-1: --PlaneSweep.num_planes)")
      ("PatchMatchStereo.sweep_candidate_extra_window_shares",
       po::value<std::string>(&extra_sweep_window_shares)->default_value(extra_sweep_window_shares),
       "with sweep_candidate, further sweeps with windows of these shares of the image's longest side "
       "(*.sweep_1.bin, *.sweep_2.bin, ...; 0.014,0.048: 9x9 and 31x31 at 640 px), further candidates of the "
       "geometric filter; none: no further sweeps")
      ("image_names", po::value<std::string>(&image_names)->default_value(""),
       "comma-separated reference images to process (empty = all of patch-match.cfg)")
      ("first_view", po::value<int>(&s.first_view)->default_value(s.first_view),
       "index range [first_view, last_view) into the patch-match.cfg entries")
      ("last_view", po::value<int>(&s.last_view)->default_value(s.last_view), "-1 = to the end")
      ("shard", po::value<std::string>(&shard)->default_value(shard),
       "i/n: take every n-th view starting at i (e.g. ${SLURM_ARRAY_TASK_ID}/8)")
      ("overwrite", po::value<bool>(&s.overwrite)->default_value(s.overwrite),
       "recompute views whose maps exist (default: skip them, so a killed run resumes)");
  // clang-format on
  for (const std::string& name : ColmapOnlyOptionNames()) {
    // clang-format off
    options->add_options()(("PatchMatchStereo." + name).c_str(), po::value<std::string>(&colmap_only_values[name]),
                           "COLMAP's PatchMatch parameter: accepted, no effect here");
    // clang-format on
  }
  filter.Add(options);
  AddMethodOptions(options, &s.method_options);
}

const OptionPresets& StereoCommandOptions::Presets() {
  static const OptionPresets presets = {"PatchMatchStereo.preset",
                                        {{"default", {}},
                                         {"quality",
                                          {{"PointMVSNet.num_iterations", "3"},
                                           {"PhotometricRefinement.steps_per_side", "24"},
                                           {"PointMVSNet.adapt_crop_share", "1"}}},
                                         {"fast",
                                          {{"PatchMatchStereo.method", "plane_sweep"},
                                           {"PlaneSweep.extra_window_shares", "0.014,0.048"},
                                           {"PlaneSweep.num_planes", "48"}}}}};
  return presets;
}

const std::vector<std::string>& StereoCommandOptions::ColmapOnlyOptionNames() {
  // COLMAP 3.8's PatchMatchOptions that tune its PatchMatch sampler, its photometric cost or its own cache.
  static const std::vector<std::string> names = {"window_radius",
                                                 "window_step",
                                                 "sigma_spatial",
                                                 "sigma_color",
                                                 "num_samples",
                                                 "ncc_sigma",
                                                 "min_triangulation_angle",
                                                 "incident_angle_sigma",
                                                 "num_iterations",
                                                 "geom_consistency_regularizer",
                                                 "geom_consistency_max_cost",
                                                 "filter_min_ncc",
                                                 "filter_min_triangulation_angle",
                                                 "filter_geom_consistency_max_cost",
                                                 "cache_size",
                                                 "write_consistency_graph"};
  return names;
}

void StereoCommandOptions::Finish(const std::string& command) {
  filter.Finish(command);
  stereo.geometric = filter.filter;
  // Either option turns the confidence filter on (both are off by default).
  stereo.filter = stereo.filter || filter.filter.use_photometric_filter;
  stereo.min_confidence = filter.filter.photometric.min_confidence;
  stereo.image_names = ParseNameList(image_names, command, "--image_names");
  stereo.extra_sweep_window_shares = extra_sweep_window_shares == "none"
                                         ? std::vector<double>()
                                         : ParseNumberList(extra_sweep_window_shares, command,
                                                           "--PatchMatchStereo.sweep_candidate_extra_window_shares");
  stereo.adapt_modules = adapt_modules == "all" ? std::vector<std::string>()
                                                : ParseNameList(adapt_modules, command, "--PointMVSNet.adapt_modules");
  FinishMethodOptions(&stereo.method_options, command);
  if (preset != "default") std::cout << "Preset: " << preset << std::endl;
  ParseShard(shard, &stereo.shard_index, &stereo.shard_count);
  if (colmap_min_num_consistent != -1) {
    if (colmap_min_num_consistent < 0) {
      throw std::invalid_argument("--PatchMatchStereo.filter_min_num_consistent must be -1 or >= 0");
    }
    stereo.geometric.consistency.min_num_consistent = colmap_min_num_consistent;
    stereo.geometric.consistency.many_sources_min_num_consistent = colmap_min_num_consistent;  // COLMAP's: one rule
  }
  for (const auto& [name, value] : colmap_only_values) {
    if (value.empty()) continue;
    std::cout << "Note: --PatchMatchStereo." << name << " " << value
              << " has no effect here (a parameter of COLMAP's PatchMatch, which this network replaces)" << std::endl;
  }
  stereo.Check();
  // More threads than cores only make them wait for each other (1000 threads took 48 s a view instead of 2 s).
  const int cores = static_cast<int>(std::thread::hardware_concurrency());
  if (cores > 0 && stereo.num_threads > cores) {
    std::cout << "Note: --PointMVSNet.num_threads " << stereo.num_threads << " is more than the " << cores
              << " cores here, which only slows the run: using " << cores << std::endl;
    stereo.num_threads = cores;
  }
}

}  // namespace mvs
