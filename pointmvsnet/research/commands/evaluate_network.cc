// SPDX-License-Identifier: BSD-3-Clause
// colmap_pointmvsnet_research evaluate_network: the paper's per-iteration table on held-out data (the network after
// each PointFlow iteration against plane-sweep NCC stereo over the same views and planes), on synthetic test scenes
// and, optionally, the TUM RGB-D pairs and the multi-view scenes merged from them. The run itself is
// pointmvsnet/training/network_evaluation.h; this file parses the options, resolves the run-time defaults and
// prints (and writes) the tables.
#include "colmap_plugin/commands/command.h"
#include "colmap_plugin/commands/refinement_options.h"
#include "colmap_plugin/formats/workspace.h"
#include "colmap_plugin/stereo/shipped_files.h"
#include "pointmvsnet/training/network_evaluation.h"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>

namespace mvs {
namespace {

constexpr const char* kSummary =
    "per-iteration accuracy table of the network against plane-sweep NCC stereo on held-out synthetic scenes "
    "and TUM RGB-D pairs";

int RunEvaluateNetwork(int argc, char** argv) {
  namespace po = boost::program_options;
  EvaluateNetworkOptions o;         // weights_path empty: the shipped weights (shipped_files.h)
  std::string output_path;          // markdown tables; empty = print only
  std::string tum_path = "auto";    // auto: the source tree's shared data (shipped_files.h); empty: skip
  std::string refinement_variants;  // ';'-separated
  po::options_description options("Options");
  // clang-format off
  options.add_options()
      ("weights_path", po::value<std::string>(&o.weights_path)->default_value(o.weights_path),
       "network weights (empty = the shipped ones)")
      ("output_path", po::value<std::string>(&output_path)->default_value(output_path, "\"\""),
       "markdown file for the tables (empty = print only)")
      ("Evaluate.num_samples", po::value<int>(&o.num_samples)->default_value(o.num_samples),
       "synthetic test views (held-out scenes and photos)")
      ("Evaluate.seed", po::value<uint64_t>(&o.seed)->default_value(o.seed), "base seed of the test scenes")
      ("Evaluate.split", po::value<std::string>(&o.split)->default_value(o.split),
       "synthetic split scored: test, or validation (to tune inference settings without touching the test set)")
      ("Evaluate.image_width", po::value<int>(&o.image_width)->default_value(o.image_width), "synthetic image width")
      ("Evaluate.image_height", po::value<int>(&o.image_height)->default_value(o.image_height), "synthetic image height")
      ("Evaluate.num_views", po::value<int>(&o.num_views)->default_value(o.num_views), "views per synthetic sample")
      ("Evaluate.num_depth_planes", po::value<int>(&o.num_depth_planes)->default_value(o.num_depth_planes),
       "depth planes D of the network's coarse stage and of the plane sweep")
      ("Evaluate.depth_spacing", po::value<std::string>(&o.depth_spacing)->default_value(o.depth_spacing),
       "spacing of those planes: linear (in depth, as trained) or inverse (in inverse depth)")
      ("Evaluate.drop_worst_sources", po::value<int>(&o.drop_worst_sources)->default_value(o.drop_worst_sources),
       "per sample, this many worst-matching sources are left out of the network's variance (occluded sources; -1 = "
       "as the weights were trained)")
      ("Evaluate.coarse_max_image_size",
       po::value<int>(&o.coarse_max_image_size)->default_value(o.coarse_max_image_size),
       "longest side the network's coarse stage sees (-1 = the full image; as --PointMVSNet.coarse_max_image_size)")
      ("Evaluate.max_far_stretch", po::value<double>(&o.max_far_stretch)->default_value(o.max_far_stretch),
       "> 1.25: the far depth bound of a synthetic view is stretched by a factor drawn in [1.25, max] (loose sparse ranges)")
      ("Evaluate.min_near_stretch", po::value<double>(&o.min_near_stretch)->default_value(o.min_near_stretch),
       "< 0.75: the near bound is stretched by a factor drawn in [min, 0.75]")
      ("Evaluate.flow_scales", po::value<std::string>(&o.flow_scales)->default_value(o.flow_scales),
       "PointFlow iteration scales")
      ("Evaluate.flow_step_fractions", po::value<std::string>(&o.flow_step_fractions)->default_value(o.flow_step_fractions),
       "PointFlow steps (fractions of the coarse interval)")
      ("Evaluate.tum_path", po::value<std::string>(&tum_path)->default_value(tum_path),
       "TUM RGB-D pairs (auto = ../shared/data/tum-rgbd-pairs beside the source tree, skipped when absent; "
       "empty = skip)")
      ("Evaluate.tum_pairs", po::value<int>(&o.tum_pairs)->default_value(o.tum_pairs), "TUM pairs to score")
      ("Evaluate.tum_multiview_views", po::value<int>(&o.tum_multiview_views)->default_value(o.tum_multiview_views),
       "reference views of the real multi-view table (TUM pairs sharing a frame merged into scenes of 3+ views; "
       "-1 = all, 0 = skip)")
      ("Evaluate.tum_multiview_sources",
       po::value<int>(&o.tum_multiview_sources)->default_value(o.tum_multiview_sources),
       "most sources per view of the multi-view table (the frames that see most of the reference)")
      ("Evaluate.tum_register_poses", po::value<bool>(&o.tum_register_poses)->default_value(o.tum_register_poses),
       "register each TUM source pose to the images through the reference's Kinect depth before scoring (pairs and "
       "multi-view scenes)")
      ("Evaluate.tum_max_image_size", po::value<int>(&o.tum_max_image_size)->default_value(o.tum_max_image_size),
       "longest side the TUM images are scaled to")
      ("Evaluate.window_radius", po::value<int>(&o.sweep.window_radius)->default_value(o.sweep.window_radius),
       "plane sweep NCC window radius (-1: a side of 3 % of the image's longest side, as patch_match_stereo)")
      ("Evaluate.sweep_inverse_depth", po::value<bool>(&o.sweep.inverse_depth)->default_value(o.sweep.inverse_depth),
       "the plane sweep's planes evenly in 1 / depth, as patch_match_stereo (0: evenly in depth, as the network's)")
      ("Evaluate.min_confidence", po::value<double>(&o.min_confidence)->default_value(o.min_confidence, "0.2"),
       "photometric filter threshold applied to both methods for the filtered rows")
      ("Evaluate.num_threads", po::value<int>(&o.num_threads)->default_value(o.num_threads), "LibTorch threads")
      ("Evaluate.fused_kernels", po::value<bool>(&o.fused_kernels)->default_value(o.fused_kernels),
       "the CPU's fused inference kernels (0: the tensor path they replace)")
      ("Evaluate.bfloat16", po::value<int>(&o.bfloat16)->default_value(o.bfloat16),
       "PointFlow's matrix products in bfloat16: 1, 0, or -1 where the CPU has AVX512_BF16")
      ;
  // clang-format on
  AddPhotometricRefinementOptions(&options, "Refinement", &o.refinement);
  // clang-format off
  options.add_options()
      ("Evaluate.refinement_variants", po::value<std::string>(&refinement_variants)->default_value(""),
       "more NCC-refined rows from the same network maps: ';'-separated 'name=value,...' overriding --Refinement.* "
       "(e.g. 'min_ncc=0.5;rounds=3')")
      ("Evaluate.dump_path", po::value<std::string>(&o.dump_path)->default_value(o.dump_path, "\"\""),
       "folder for per-view PNGs: reference image, which sources see it (black none, grey some, white all), true / "
       "network / sweep depth (colours over the view's range) "
       "and their errors (black: within 1 %, white: 5 % or more, red: no depth); the same maps as COLMAP .bin "
       "(truth, seen truth, coarse, network, confidences, sweep) and the depth range");
  // clang-format on
  if (!ParseCommandOptions("evaluate_network", kSummary, options, argc, argv)) return 0;
  if (o.weights_path.empty()) o.weights_path = ShippedWeightsPath();
  o.tum_path = tum_path;
  std::stringstream variants(refinement_variants);
  for (std::string variant; std::getline(variants, variant, ';');)
    if (!variant.empty()) o.refinement_variants.push_back(variant);
  if (tum_path == "auto")
    o.tum_path = std::filesystem::is_directory(DefaultTumPairsPath()) ? DefaultTumPairsPath() : "";

  const auto start = std::chrono::steady_clock::now();
  const NetworkEvaluation evaluation = EvaluateNetwork(o);
  std::printf("\n%s", evaluation.markdown.c_str());
  if (!output_path.empty()) WriteFileAtomically(output_path, evaluation.markdown);
  std::printf("Elapsed time: %.3f [minutes]\n",
              std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() / 60);
  return 0;
}

}  // namespace

MVS_REGISTER_COMMAND("evaluate_network", RunEvaluateNetwork, kSummary);

}  // namespace mvs
