// SPDX-License-Identifier: BSD-3-Clause
#include "colmap_plugin/commands/refinement_options.h"

#include <sstream>

namespace mvs {

namespace po = boost::program_options;

namespace {
std::string Text(double value) {  // as --help shows it: 0.4, not 0.40000000000000002
  std::ostringstream text;
  text << value;
  return text.str();
}
}  // namespace

void AddPhotometricRefinementOptions(po::options_description* options, const std::string& section,
                                     PhotometricRefinementOptions* r) {
  const std::string s = section + ".";
  // clang-format off
  options->add_options()
      ((s + "rounds").c_str(), po::value<int>(&r->rounds)->default_value(r->rounds),
       "rounds of the NCC search around the network's depth (0: none)")
      ((s + "search_range").c_str(),
       po::value<double>(&r->search_range)->default_value(r->search_range, Text(r->search_range)),
       "first round's relative depth offsets tested on each side")
      ((s + "steps_per_side").c_str(), po::value<int>(&r->steps_per_side)->default_value(r->steps_per_side),
       "first round's hypotheses on each side of the depth")
      ((s + "refine_steps_per_side").c_str(),
       po::value<int>(&r->refine_steps_per_side)->default_value(r->refine_steps_per_side),
       "later rounds search one step of the round before on each side, in this many steps")
      ((s + "window_radius").c_str(), po::value<int>(&r->window_radius)->default_value(r->window_radius),
       "NCC window radius ((2 r + 1)^2 pixels of the map)")
      ((s + "min_ncc").c_str(),
       po::value<double>(&r->min_ncc)->default_value(r->min_ncc, Text(r->min_ncc)),
       "best mean NCC below this keeps the network's depth")
      ((s + "min_peak_margin").c_str(),
       po::value<double>(&r->min_peak_margin)->default_value(r->min_peak_margin, Text(r->min_peak_margin)),
       "the best NCC must exceed the mean over the searched depths by this much (edges and gradients match along "
       "themselves: no peak)")
      ((s + "min_gain").c_str(),
       po::value<double>(&r->min_gain)->default_value(r->min_gain, Text(r->min_gain)),
       "first round: a move beyond gain_free_range must raise the NCC over that at the search's centre (the "
       "network's depth, blurred with first_shape_sigma) by this much")
      ((s + "gain_free_range").c_str(),
       po::value<double>(&r->gain_free_range)->default_value(r->gain_free_range, Text(r->gain_free_range)),
       "relative moves up to this need no min_gain")
      ((s + "min_texture_sigma").c_str(),
       po::value<double>(&r->min_texture_sigma)->default_value(r->min_texture_sigma, Text(r->min_texture_sigma)),
       "reference windows flatter than this (grey levels) keep the network's depth")
      ((s + "num_best_sources").c_str(), po::value<int>(&r->num_best_sources)->default_value(r->num_best_sources),
       "NCC averaged over the best this many sources that see the window (0: all)")
      ((s + "first_shape_sigma").c_str(),
       po::value<double>(&r->first_shape_sigma)->default_value(r->first_shape_sigma, Text(r->first_shape_sigma)),
       "first round: windows follow the network's depth blurred by a Gaussian of this sigma (map pixels; 0: none)")
      ((s + "shape_median_size").c_str(),
       po::value<int>(&r->shape_median_size)->default_value(r->shape_median_size),
       "later rounds: windows follow this median (3 or 5) of the round before's map and search twice the range "
       "around it (0: the map itself)")
      ((s + "drop_unconfirmed").c_str(),
       po::value<int>(&r->drop_unconfirmed)->default_value(r->drop_unconfirmed),
       "pixels no round found an NCC peak for: 0 keep the network's depth, 1 drop it where the window has texture, "
       "2 drop it everywhere (also the unrefined candidate)");
  // clang-format on
}

}  // namespace mvs
