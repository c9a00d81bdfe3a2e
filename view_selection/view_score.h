// SPDX-License-Identifier: BSD-3-Clause
// Source-view selection for a reference view: MVSNet's pair score over shared sparse points, and the
// patch-match.cfg entry of each reference ("__auto__, N", "__all__" or an explicit list).
#pragma once

#include "colmap_plugin/formats/workspace.h"

#include <cstddef>
#include <string>
#include <vector>

namespace mvs {

// score(i, j) = sum over sparse points seen by both views of G(theta), theta = angle (degrees) at the point
// between the two camera centres, G = exp(-(theta - theta0)^2 / (2 sigma^2)), sigma = sigma_below when
// theta <= theta0, else sigma_above. Defaults are MVSNet's.
struct ViewScoreOptions {
  double theta0_deg = 5.0;
  double sigma_below_deg = 1.0;
  double sigma_above_deg = 10.0;

  void Check() const;
};

// G(theta) of one shared point.
double TriangulationAngleWeight(double theta_deg, const ViewScoreOptions& options = {});

// Score of every view against `reference` (index into views(); the reference itself gets 0). Views must
// list the sparse points they observe (View::point3D_ids) and the model must hold those points.
std::vector<double> ComputeViewScores(const std::vector<View>& views, const SparseModel& model, size_t reference,
                                      const ViewScoreOptions& options = {});
std::vector<double> ComputeViewScores(const Workspace& workspace, size_t reference,
                                      const ViewScoreOptions& options = {});

struct ScoredView {
  size_t view_index = 0;  // into Workspace::views()
  std::string name;
  double score = 0.0;
};

struct SourceViewSelection {
  size_t reference = 0;  // into Workspace::views()
  std::string reference_name;
  std::vector<ScoredView> sources;  // in the order dense stereo should use them
};

// Sources of one patch-match.cfg entry:
//   kAuto      the best `auto_count` views by score, best first; views sharing no sparse point (score 0)
//              are never picked, so a reference may get fewer than N;
//   kAll       every other view, best first (ties by view order), zero scores included;
//   kExplicit  the listed views in the file's order (with their scores); the reference itself and
//              duplicates are errors.
SourceViewSelection SelectSourceViews(const Workspace& workspace, const PatchMatchEntry& entry,
                                      const ViewScoreOptions& options = {});
// One selection per entry of the workspace's stereo/patch-match.cfg (missing file: "__auto__, 20" for all).
std::vector<SourceViewSelection> SelectSourceViews(const Workspace& workspace, const ViewScoreOptions& options = {});

}  // namespace mvs
