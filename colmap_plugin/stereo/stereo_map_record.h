// SPDX-License-Identifier: BSD-3-Clause
// The record of what makes a view's photometric maps in patch_match_stereo (colmap_plugin/formats/map_record.h):
// every option that changes them, for the method in use, with the weights' SHA-256, the processing size, the
// sources and the depth range. A view whose record differs is recomputed, and the log says which settings differ.
#pragma once

#include "colmap_plugin/formats/map_record.h"
#include "colmap_plugin/stereo/stereo_runner.h"

#include <string>
#include <vector>

namespace mvs {

// "patch_match_stereo" or "import_depth_maps": the made_by value of a record.
inline constexpr const char* kStereoRecordMaker = "patch_match_stereo";
inline constexpr const char* kImportRecordMaker = "import_depth_maps";

struct StereoViewSettings {
  int width = 0, height = 0;  // the maps' size (NetworkImageSize of the view under max_image_size)
  // The sizes the network and the sweeps worked at (StereoOptions' working sizes); recorded where smaller than the
  // maps', so that the records of views below the working sizes read as before those existed.
  int network_width = 0, network_height = 0, sweep_width = 0, sweep_height = 0;
  std::vector<std::string> sources;  // the sources used, best first
  double depth_min = 0, depth_max = 0;
};

// `weights_sha256`: of the base weights for the network ("" for a method without weights).
MapRecord StereoMapRecord(const StereoOptions& options, const std::string& weights_sha256,
                          const StereoViewSettings& view);

// The record import_depth_maps writes: its maps were made outside, at this size, from `input_path`.
MapRecord ImportedMapRecord(const std::string& input_path, int width, int height);

}  // namespace mvs
