// SPDX-License-Identifier: BSD-3-Clause
// Command-line form of PhotometricRefinementOptions (--<section>.rounds, ...), shared by patch_match_stereo,
// dense, batch and evaluate_network so that the same search runs under the same names.
#pragma once

#include "pointmvsnet/methods/photometric_refinement.h"

#include <boost/program_options.hpp>

#include <string>

namespace mvs {

void AddPhotometricRefinementOptions(boost::program_options::options_description* options, const std::string& section,
                                     PhotometricRefinementOptions* refinement);

}  // namespace mvs
