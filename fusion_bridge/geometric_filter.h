// SPDX-License-Identifier: BSD-3-Clause
// Geometric consistency filter (COLMAP's PatchMatch geometric filtering / MVSNet's depth filter): each depth
// is back-projected, projected into a source view, the source depth there is back-projected and projected
// back into the reference ("forward-backward"). A source view agrees when the round trip lands within
// max_reprojection_error pixels and its depth within max_relative_depth_error of the reference depth. Pixels
// on which fewer than min_num_consistent source views agree are removed.
#pragma once

#include "colmap_plugin/formats/camera.h"
#include "colmap_plugin/formats/map_kinds.h"
#include "colmap_plugin/formats/mat_file.h"
#include "colmap_plugin/formats/workspace.h"
#include "fusion_bridge/normals.h"
#include "fusion_bridge/photometric_filter.h"

#include <cstddef>
#include <string>
#include <vector>

namespace mvs {

// Defaults chosen on the real validation (docs/quality.md, "Filters on real images"): on the TUM multi-view
// scenes, with 2-5 sources a view, 2 agreeing sources everywhere (COLMAP's rule) lose the pixels only one of
// two or three sources sees; with 4 or more sources they gain.
struct ConsistencyOptions {
  double max_reprojection_error = 1.0;     // pixels of the reference map
  double max_relative_depth_error = 0.01;  // |d_back - d| / d
  // Instead of max_relative_depth_error for a view with further candidate depths (CameraDepthMap::alternatives):
  // with the refined depth and three sweeps a pixel, and as many per source, a loose check lets chance agreements
  // through. The value is the real validation's best (docs/quality.md, "Filters on real images"); the plane sweep
  // alone, without candidates, is best near max_relative_depth_error's.
  double candidates_max_relative_depth_error = 0.004;
  int min_num_consistent = 1;  // COLMAP's filter_min_num_consistent (COLMAP: 2)
  // A view checked against at least many_sources sources needs many_sources_min_num_consistent of them instead
  // (when that is larger): with 2-3 sources a second one sees only part of the view, with 4 or more a lone
  // confirmation is more often the network's own bias, repeated in every view.
  int many_sources = 4;
  int many_sources_min_num_consistent = 2;
  // Between candidate depths as many sources agree with, take the one they disagree with least (the sum of
  // their relative depth and reprojection errors, each over its limit); false: the earliest candidate.
  bool break_ties_by_disagreement = true;

  // The agreeing sources a depth of a view with num_sources sources needs.
  int MinNumConsistent(size_t num_sources) const;
  // The depth error a view is checked with: candidates_max_relative_depth_error where it has alternatives.
  double MaxRelativeDepthError(bool has_alternatives) const;

  void Check() const;
};

struct CameraDepthMap {
  const MatFile* depth = nullptr;  // 1 channel, <= 0 invalid
  PinholeCamera camera;            // for the map's own resolution
  // Further candidate depths per pixel (each the size of `depth`, <= 0 none; a null entry is a missing map),
  // e.g. the network's depth before the photometric refinement and the plane sweep's. A source agrees with a
  // reference depth when any of its candidates does; a reference pixel takes the candidate most sources agree
  // with (ties: ConsistencyOptions::break_ties_by_disagreement, else the earliest, `depth` first).
  std::vector<const MatFile*> alternatives;
};

// Number of source views that agree with each reference pixel's depth (its alternatives are not looked at; 0 where
// the depth is invalid), row-major, width * height entries.
std::vector<int> CountConsistentViews(const CameraDepthMap& reference, const std::vector<CameraDepthMap>& sources,
                                      const ConsistencyOptions& options);

// Per pixel, the candidate (the reference's depth or one of its alternatives) most source views agree with;
// `num_alternative` gets the pixels that took an alternative.
MatFile ChooseConsistentDepths(const CameraDepthMap& reference, const std::vector<CameraDepthMap>& sources,
                               const ConsistencyOptions& options, size_t* num_alternative = nullptr);

// The reference depth (chosen as by ChooseConsistentDepths where it has alternatives) with every pixel below
// min_num_consistent set to 0; `num_kept` gets the survivors.
MatFile FilterDepthMapGeometrically(const CameraDepthMap& reference, const std::vector<CameraDepthMap>& sources,
                                    const ConsistencyOptions& options, size_t* num_kept = nullptr);

struct GeometricFilterOptions {
  ConsistencyOptions consistency;
  // Applied in memory to every input depth map that has stereo/confidence_maps/<name>.bin, before the check.
  // Off by default: on the real validation the confidence threshold removed more good depths than bad ones
  // (docs/quality.md, "Filters").
  bool use_photometric_filter = false;
  PhotometricFilterOptions photometric;
  NormalMapOptions normals;
  // Compute the input normal maps from depth even where they exist (after the depth maps were replaced; a
  // stale normal map would give fusion wrong normals).
  bool recompute_normals = false;
  std::string input_type = "photometric";  // maps read: stereo/{depth,normal}_maps/<name>.<input_type>.bin
  std::string output_type = "geometric";   // maps written
  // Where stereo/depth_maps/<name>.<type>.bin exists for a type listed here, it is a further candidate of the
  // view (CameraDepthMap::alternatives) and the output normals are computed from the chosen depths. Empty = none.
  // Only candidate kinds (IsCandidateMapKind, colmap_plugin/formats/map_kinds.h) are accepted.
  std::vector<std::string> alternative_types = CandidateMapKinds(kDefaultNumSweepCandidates);
  // Sources of each reference: its patch-match.cfg selection (MVSNet score), restricted to views with input
  // depth maps, the first max_num_source_views of them (-1 = all).
  int max_num_source_views = -1;
  std::vector<std::string> image_names;  // references to filter; empty = every view with an input depth map
  int num_threads = -1;                  // -1 = hardware concurrency
  bool verbose = true;                   // progress on stdout, COLMAP style

  void Check() const;
};

struct GeometricFilterViewResult {
  std::string name;
  size_t num_sources = 0;
  size_t num_input = 0;  // valid input depths
  size_t num_after_photometric = 0;
  size_t num_kept = 0;                        // valid after the geometric filter
  size_t num_alternative = 0;                 // pixels that took an alternative depth
  std::vector<size_t> num_from_alternatives;  // of them, per alternative type (options' order)
};

struct GeometricFilterResult {
  std::vector<GeometricFilterViewResult> views;  // in the workspace's view order
  double seconds = 0.0;
};

// Reads the input depth maps (and normal maps; missing ones, or all with recompute_normals, are computed from
// depth and written under the input type too), filters every reference and writes
// stereo/depth_maps/<name>.<output_type>.bin and stereo/normal_maps/<name>.<output_type>.bin (normals zeroed where the
// depth was removed). Existing outputs are overwritten. Errors name the file. Writes the record (FilterRecordPath)
// last.
GeometricFilterResult GeometricFilter(const Workspace& workspace, const GeometricFilterOptions& options);

}  // namespace mvs
