// SPDX-License-Identifier: BSD-3-Clause
// What `import_depth_maps` runs: depth maps from elsewhere (ground truth of a rendered scene, another MVS tool) taken
// into a workspace as COLMAP photometric maps with normals and a record saying where they came from, so that the
// filters, a later patch_match_stereo (which keeps them) and `colmap stereo_fusion` take them as they are.
#pragma once

#include "colmap_plugin/formats/workspace.h"
#include "fusion_bridge/normals.h"

#include <string>

namespace mvs {

// Imports <input_path>/<name>.bin for every view that has one: each is checked (the image's size or a smaller one of
// the same aspect) before anything is written, so a bad file leaves the workspace as it was; the view's stale
// confidence and candidate maps are removed. Without `overwrite`, existing photometric maps stay. Returns how many
// it wrote; throws naming the file on a bad one, or when no map matches an image.
int ImportDepthMaps(const Workspace& workspace, const std::string& input_path, bool overwrite,
                    const NormalMapOptions& normals);

}  // namespace mvs
