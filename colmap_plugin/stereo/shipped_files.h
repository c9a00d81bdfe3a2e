// SPDX-License-Identifier: BSD-3-Clause
// Where the product's own files are at run time, so that no default depends on the machine it was built on:
// beside an installed binary (<prefix>/bin/colmap_pointmvsnet -> <prefix>/share/colmap_pointmvsnet/), else
// in the source tree the binary was built from.
#pragma once

#include <string>

namespace mvs {

// The shipped network: <prefix>/share/colmap_pointmvsnet/weights/point_mvsnet.weights, else
// <source>/weights/point_mvsnet.weights. Returns the installed path when neither exists (for the error).
std::string ShippedWeightsPath();
// A shipped script: <prefix>/share/colmap_pointmvsnet/scripts/<name>, else <source>/scripts/<name>.
std::string ShippedScriptPath(const std::string& name);

// The user's binary, for tools that run it as a process: colmap_pointmvsnet of the build tree when this is the
// build tree's research binary, else the one beside this executable (installed: <prefix>/bin).
std::string ProductBinaryPath();

// The TUM RGB-D validation pairs of the source tree's shared data (<source>/../shared/data/tum-rgbd-pairs).
std::string DefaultTumPairsPath();

}  // namespace mvs
