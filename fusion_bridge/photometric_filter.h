// SPDX-License-Identifier: BSD-3-Clause
// Photometric filter: drops depth pixels whose network confidence is low (Point-MVSNet's post-processing).
#pragma once

#include "colmap_plugin/formats/mat_file.h"

#include <string>
#include <vector>

namespace mvs {

struct PhotometricFilterOptions {
  // Minimum confidence for channel k of the confidence map: Point-MVSNet's maps hold the coarse probability and
  // the PointFlow probability (authors' code: 0.2 and 0.1). One value applies to every channel; a map with fewer
  // channels than values uses the first ones (a 1-channel map: the first); more channels than values (other
  // than one value) is an error. A pixel is kept when every channel reaches its threshold. All zeros disables.
  std::vector<double> min_confidence = {0.2, 0.1};

  void Check() const;
  bool Enabled() const;
};

// Parses "0.2" or "0.2,0.1" (the command-line form).
std::vector<double> ParseConfidenceThresholds(const std::string& text);

// Sets depth to 0 where the confidence is below its threshold and returns how many valid pixels it removed.
// The confidence map may have another resolution than the depth map: each depth pixel reads the confidence
// pixel at the same image point (nearest). Errors name `confidence_name`.
size_t ApplyPhotometricFilter(const MatFile& confidence, const PhotometricFilterOptions& options, MatFile* depth,
                              const std::string& confidence_name = "confidence map");

}  // namespace mvs
