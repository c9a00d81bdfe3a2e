// SPDX-License-Identifier: BSD-3-Clause
#include "view_selection/view_score.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>
#include <unordered_map>

namespace mvs {

void ViewScoreOptions::Check() const {
  if (!(sigma_below_deg > 0.0) || !(sigma_above_deg > 0.0)) {
    throw std::runtime_error("view score: sigma_below_deg and sigma_above_deg must be > 0");
  }
  if (!(theta0_deg >= 0.0 && theta0_deg < 180.0)) {
    throw std::runtime_error("view score: theta0_deg must lie in [0, 180)");
  }
}

double TriangulationAngleWeight(double theta_deg, const ViewScoreOptions& options) {
  const double sigma = theta_deg <= options.theta0_deg ? options.sigma_below_deg : options.sigma_above_deg;
  const double d = theta_deg - options.theta0_deg;
  return std::exp(-d * d / (2.0 * sigma * sigma));
}

std::vector<double> ComputeViewScores(const std::vector<View>& views, const SparseModel& model, size_t reference,
                                      const ViewScoreOptions& options) {
  options.Check();
  if (reference >= views.size()) {
    throw std::runtime_error("view score: reference index " + std::to_string(reference) + " out of range (" +
                             std::to_string(views.size()) + " views)");
  }
  std::unordered_map<uint32_t, size_t> index_by_image_id;
  for (size_t i = 0; i < views.size(); ++i) index_by_image_id[views[i].image_id] = i;

  std::vector<double> scores(views.size(), 0.0);
  const View& ref = views[reference];
  const Eigen::Vector3d ref_center = ref.Center();
  std::vector<Eigen::Vector3d> centers(views.size());
  for (size_t i = 0; i < views.size(); ++i) centers[i] = views[i].Center();

  for (const uint64_t point_id : ref.point3D_ids) {
    const auto point_it = model.points3D.find(point_id);
    if (point_it == model.points3D.end()) {
      throw std::runtime_error("view score: view " + ref.name + " observes point3D " + std::to_string(point_id) +
                               ", which the sparse model lacks");
    }
    const Point3D& point = point_it->second;
    const Eigen::Vector3d to_ref = ref_center - point.xyz;
    // A track may list an image twice (two features on one point): count each view once.
    std::set<size_t> seen_by;
    for (const TrackElement& element : point.track) {
      const auto it = index_by_image_id.find(element.image_id);
      if (it != index_by_image_id.end() && it->second != reference) seen_by.insert(it->second);
    }
    for (const size_t j : seen_by) {
      const Eigen::Vector3d to_src = centers[j] - point.xyz;
      const double denom = to_ref.norm() * to_src.norm();
      if (denom <= 0.0) continue;  // a camera centre on the point: no angle
      const double cos_theta = std::clamp(to_ref.dot(to_src) / denom, -1.0, 1.0);
      const double theta_deg = std::acos(cos_theta) * 180.0 / M_PI;
      scores[j] += TriangulationAngleWeight(theta_deg, options);
    }
  }
  return scores;
}

std::vector<double> ComputeViewScores(const Workspace& workspace, size_t reference, const ViewScoreOptions& options) {
  return ComputeViewScores(workspace.views(), workspace.model(), reference, options);
}

namespace {

std::vector<ScoredView> RankByScore(const Workspace& workspace, size_t reference, const std::vector<double>& scores) {
  std::vector<ScoredView> ranked;
  for (size_t j = 0; j < scores.size(); ++j) {
    if (j != reference) ranked.push_back({j, workspace.view(j).name, scores[j]});
  }
  std::stable_sort(ranked.begin(), ranked.end(),
                   [](const ScoredView& a, const ScoredView& b) { return a.score > b.score; });
  return ranked;
}

}  // namespace

SourceViewSelection SelectSourceViews(const Workspace& workspace, const PatchMatchEntry& entry,
                                      const ViewScoreOptions& options) {
  SourceViewSelection selection;
  selection.reference = workspace.ViewIndex(entry.reference);
  selection.reference_name = entry.reference;
  const std::vector<double> scores = ComputeViewScores(workspace, selection.reference, options);

  switch (entry.kind) {
    case PatchMatchEntry::Kind::kAuto: {
      if (entry.auto_count <= 0) {
        throw std::runtime_error("patch-match.cfg: reference " + entry.reference +
                                 ": __auto__ needs a positive number of sources, got " +
                                 std::to_string(entry.auto_count));
      }
      for (const ScoredView& view : RankByScore(workspace, selection.reference, scores)) {
        if (selection.sources.size() >= static_cast<size_t>(entry.auto_count) || view.score <= 0.0) break;
        selection.sources.push_back(view);
      }
      break;
    }
    case PatchMatchEntry::Kind::kAll:
      selection.sources = RankByScore(workspace, selection.reference, scores);
      break;
    case PatchMatchEntry::Kind::kExplicit: {
      std::set<size_t> used;
      for (const std::string& name : entry.source_names) {
        const size_t index = workspace.ViewIndex(name);
        if (index == selection.reference) {
          throw std::runtime_error("patch-match.cfg: reference " + entry.reference + " lists itself as a source");
        }
        if (!used.insert(index).second) {
          throw std::runtime_error("patch-match.cfg: reference " + entry.reference + " lists source " + name +
                                   " twice");
        }
        selection.sources.push_back({index, name, scores[index]});
      }
      break;
    }
  }
  return selection;
}

std::vector<SourceViewSelection> SelectSourceViews(const Workspace& workspace, const ViewScoreOptions& options) {
  std::vector<SourceViewSelection> selections;
  for (const PatchMatchEntry& entry : workspace.ReadPatchMatchEntries()) {
    selections.push_back(SelectSourceViews(workspace, entry, options));
  }
  return selections;
}

}  // namespace mvs
