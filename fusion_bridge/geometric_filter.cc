// SPDX-License-Identifier: BSD-3-Clause
#include "fusion_bridge/geometric_filter.h"

#include "fusion_bridge/depth_sampling.h"
#include "fusion_bridge/filter_record.h"
#include "view_selection/view_score.h"

#include <Eigen/Dense>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <limits>
#include <map>
#include <mutex>
#include <numeric>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace mvs {

namespace fs = std::filesystem;

void ConsistencyOptions::Check() const {
  if (!(max_reprojection_error > 0.0)) throw std::runtime_error("geometric filter: max_reprojection_error must be > 0");
  if (!(max_relative_depth_error > 0.0)) {
    throw std::runtime_error("geometric filter: max_relative_depth_error must be > 0");
  }
  if (!(candidates_max_relative_depth_error > 0.0)) {
    throw std::runtime_error("geometric filter: candidates_max_relative_depth_error must be > 0");
  }
  if (min_num_consistent < 0) throw std::runtime_error("geometric filter: min_num_consistent must be >= 0");
  if (many_sources < 1) throw std::runtime_error("geometric filter: many_sources must be >= 1");
  if (many_sources_min_num_consistent < 0) {
    throw std::runtime_error("geometric filter: many_sources_min_num_consistent must be >= 0");
  }
}

double ConsistencyOptions::MaxRelativeDepthError(bool has_alternatives) const {
  return has_alternatives ? candidates_max_relative_depth_error : max_relative_depth_error;
}

int ConsistencyOptions::MinNumConsistent(size_t num_sources) const {
  if (num_sources >= static_cast<size_t>(many_sources))
    return std::max(min_num_consistent, many_sources_min_num_consistent);
  return min_num_consistent;
}

void GeometricFilterOptions::Check() const {
  consistency.Check();
  photometric.Check();
  normals.Check();
  const auto check_type = [](const std::string& type, const char* what) {
    if (type.empty() || type.find('/') != std::string::npos || type.find('.') != std::string::npos) {
      throw std::runtime_error(std::string("geometric filter: bad ") + what + " '" + type + "'");
    }
  };
  check_type(input_type, "input_type");
  check_type(output_type, "output_type");
  std::set<std::string> seen;
  for (const std::string& type : alternative_types) {
    check_type(type, "alternative type");
    if (!IsCandidateMapKind(type)) {
      throw std::runtime_error("geometric filter: alternative type '" + type +
                               "' names no candidate map (unrefined, sweep, sweep_1, sweep_2, ...)");
    }
    if (type == input_type || type == output_type) {
      throw std::runtime_error("geometric filter: alternative type '" + type +
                               "' must differ from input_type and output_type");
    }
    if (!seen.insert(type).second)
      throw std::runtime_error("geometric filter: alternative type '" + type + "' listed twice");
  }
  if (input_type == output_type) {
    throw std::runtime_error("geometric filter: input_type and output_type must differ (both '" + input_type + "')");
  }
  if (max_num_source_views == 0 || max_num_source_views < -1) {
    throw std::runtime_error("geometric filter: max_num_source_views must be -1 (all) or > 0");
  }
  if (num_threads != -1 && num_threads < 1) {
    throw std::runtime_error("geometric filter: num_threads must be -1 (all cores) or >= 1, got " +
                             std::to_string(num_threads));
  }
}

namespace {

void CheckMap(const CameraDepthMap& map, const char* what) {
  if (map.depth == nullptr || map.depth->empty() || map.depth->channels() != 1) {
    throw std::runtime_error(std::string("geometric filter: ") + what + " needs a non-empty 1-channel depth map");
  }
  if (map.camera.width != map.depth->width() || map.camera.height != map.depth->height()) {
    throw std::runtime_error(std::string("geometric filter: ") + what + " camera is " +
                             std::to_string(map.camera.width) + "x" + std::to_string(map.camera.height) +
                             " but its depth map is " + std::to_string(map.depth->width()) + "x" +
                             std::to_string(map.depth->height()));
  }
}

void CheckAlternatives(const CameraDepthMap& map, const char* what) {
  for (const MatFile* alternative : map.alternatives) {
    if (alternative == nullptr) continue;
    if (alternative->channels() != 1 || alternative->width() != map.depth->width() ||
        alternative->height() != map.depth->height()) {
      throw std::runtime_error(std::string("geometric filter: ") + what + " alternative depth map is " +
                               std::to_string(alternative->width()) + "x" + std::to_string(alternative->height()) +
                               "x" + std::to_string(alternative->channels()) + " but its depth map is " +
                               std::to_string(map.depth->width()) + "x" + std::to_string(map.depth->height()) + "x1");
    }
  }
}

size_t CountValid(const MatFile& depth) {
  return static_cast<size_t>(std::count_if(depth.data().begin(), depth.data().end(), [](float d) { return d > 0.0f; }));
}

constexpr double kNoAgreement = std::numeric_limits<double>::infinity();

// One source view's round trip, with the transforms precomputed: reference pixel -> source -> reference.
struct SourceCheck {
  const MatFile* depth;
  std::vector<const MatFile*> alternatives;  // the non-null ones
  Eigen::Matrix3d H_rs;                      // K_s R_rs K_r^-1: reference pixel ray to source pixel (times depth)
  Eigen::Vector3d h_rs;                      // K_s t_rs
  Eigen::Matrix3d R_sr_K_s_inv;              // R_sr K_s^-1: source pixel ray to the reference frame
  Eigen::Vector3d t_sr;

  SourceCheck(const CameraDepthMap& reference, const CameraDepthMap& source) : depth(source.depth) {
    for (const MatFile* alternative : source.alternatives) {
      if (alternative != nullptr) alternatives.push_back(alternative);
    }
    const Eigen::Matrix3d R_rs = source.camera.R * reference.camera.R.transpose();
    const Eigen::Vector3d t_rs = source.camera.t - R_rs * reference.camera.t;
    H_rs = source.camera.K * R_rs * reference.camera.K.inverse();
    h_rs = source.camera.K * t_rs;
    R_sr_K_s_inv = R_rs.transpose() * source.camera.K.inverse();
    t_sr = -R_rs.transpose() * t_rs;
  }

  // How far the source is from depth d at reference pixel (c, r) (K_r maps the round trip back to pixels): the
  // smallest RoundTripDisagreement of its candidates, kNoAgreement where none agrees. `first`: the first agreeing
  // candidate's, which is enough to count agreement.
  double Disagreement(int c, int r, double d, const Eigen::Matrix3d& K_r, const ConsistencyOptions& options,
                      double max_error_sq, bool first) const {
    const Eigen::Vector3d q = d * (H_rs * Eigen::Vector3d(c, r, 1.0)) + h_rs;  // source pixel * its depth
    if (!(q.z() > 0.0)) return kNoAgreement;
    const double x = q.x() / q.z();
    const double y = q.y() / q.z();
    // The ray back from (x, y), shared by the candidates, made at the first one with a depth (most samples of
    // an inconsistent pixel have none).
    Eigen::Vector3d ray;
    bool has_ray = false;
    const auto round_trip = [&](double d_src) {
      if (!(d_src > 0.0)) return kNoAgreement;
      if (!has_ray) ray = R_sr_K_s_inv * Eigen::Vector3d(x, y, 1.0), has_ray = true;
      return RoundTripDisagreement(d_src, ray, c, r, d, K_r, options, max_error_sq);
    };
    const double d_main = SampleDepth(*depth, x, y);
    double best = round_trip(d_main);
    double last_sampled = d_main;
    for (const MatFile* alternative : alternatives) {
      if (first && best < kNoAgreement) return best;
      // A candidate that samples the depth just tested (where the sweeps or the refinement agree) gives the same
      // round trip.
      const double d_src = SampleDepth(*alternative, x, y);
      if (d_src == last_sampled || d_src == d_main) continue;
      last_sampled = d_src;
      best = std::min(best, round_trip(d_src));
    }
    return best;
  }

  // Where source depth d_src at source pixel (x, y) lands back on reference pixel (c, r) at about depth d, the
  // relative depth error and the reprojection error, each over its limit, summed (0..2); else kNoAgreement.
  // `ray`: R_sr K_s^-1 (x, y, 1).
  double RoundTripDisagreement(double d_src, const Eigen::Vector3d& ray, int c, int r, double d,
                               const Eigen::Matrix3d& K_r, const ConsistencyOptions& options,
                               double max_error_sq) const {
    if (!(d_src > 0.0)) return kNoAgreement;
    const Eigen::Vector3d back = d_src * ray + t_sr;
    if (!(back.z() > 0.0)) return kNoAgreement;
    const double depth_error = std::abs(back.z() - d) / (options.max_relative_depth_error * d);
    if (depth_error > 1.0) return kNoAgreement;
    const Eigen::Vector3d p = K_r * back;
    const double dx = p.x() / p.z() - c;
    const double dy = p.y() / p.z() - r;
    const double error_sq = dx * dx + dy * dy;
    if (error_sq > max_error_sq) return kNoAgreement;
    return depth_error + std::sqrt(error_sq / max_error_sq);
  }
};

std::vector<SourceCheck> SourceChecks(const CameraDepthMap& reference, const std::vector<CameraDepthMap>& sources,
                                      const ConsistencyOptions& options) {
  options.Check();
  CheckMap(reference, "reference");
  CheckAlternatives(reference, "reference");
  for (const CameraDepthMap& source : sources) {
    CheckMap(source, "source");
    CheckAlternatives(source, "source");
  }
  std::vector<SourceCheck> checks;
  checks.reserve(sources.size());
  for (const CameraDepthMap& source : sources) checks.emplace_back(reference, source);
  return checks;
}

// Sources agreeing with depth d at (c, r), counting up to `enough`.
int CountAgreeing(const std::vector<SourceCheck>& checks, int c, int r, double d, const Eigen::Matrix3d& K_r,
                  const ConsistencyOptions& options, double max_error_sq, int enough) {
  int count = 0;
  if (!(d > 0.0)) return count;
  for (const SourceCheck& check : checks) {
    if (check.Disagreement(c, r, d, K_r, options, max_error_sq, true) < kNoAgreement && ++count >= enough) break;
  }
  return count;
}

// How well one candidate depth is confirmed: the sources agreeing with it and their summed disagreement.
struct Agreement {
  int count = 0;
  double disagreement = 0.0;

  // More sources, or as many (some) with less disagreement when ties are broken so. (Weighting each source by
  // how well it agrees instead made no measurable difference on the real validation.)
  bool BetterThan(const Agreement& other, const ConsistencyOptions& options) const {
    if (count != other.count) return count > other.count;
    return options.break_ties_by_disagreement && count > 0 && disagreement < other.disagreement;
  }
};

Agreement MeasureAgreement(const std::vector<SourceCheck>& checks, int c, int r, double d, const Eigen::Matrix3d& K_r,
                           const ConsistencyOptions& options, double max_error_sq) {
  Agreement agreement;
  if (!(d > 0.0)) return agreement;
  for (const SourceCheck& check : checks) {
    // Without the tie-break only the count matters: the first agreeing candidate of each source is enough.
    const double disagreement =
        check.Disagreement(c, r, d, K_r, options, max_error_sq, !options.break_ties_by_disagreement);
    if (disagreement < kNoAgreement) {
      ++agreement.count;
      agreement.disagreement += disagreement;
    }
  }
  return agreement;
}

// The chosen depth of every pixel (the candidate most sources agree with; on a tie the one they disagree with
// least, or the earliest) and its consistent-view count, capped at `enough` where there is no other candidate
// to compare with.
// `num_from_alternatives` (when given) gets, per entry of reference.alternatives, the pixels that took it.
MatFile ChooseAndCount(const CameraDepthMap& reference, const std::vector<CameraDepthMap>& sources,
                       const ConsistencyOptions& given_options, int enough, std::vector<int>* counts,
                       std::vector<size_t>* num_from_alternatives) {
  ConsistencyOptions options = given_options;
  options.max_relative_depth_error = given_options.MaxRelativeDepthError(std::any_of(
      reference.alternatives.begin(), reference.alternatives.end(), [](const MatFile* map) { return map != nullptr; }));
  const std::vector<SourceCheck> checks = SourceChecks(reference, sources, options);
  const MatFile& ref_depth = *reference.depth;
  const int width = ref_depth.width();
  const int height = ref_depth.height();
  const double max_error_sq = options.max_reprojection_error * options.max_reprojection_error;
  const Eigen::Matrix3d& K_r = reference.camera.K;
  MatFile chosen = ref_depth;
  counts->assign(static_cast<size_t>(width) * height, 0);
  const size_t num_alternatives = reference.alternatives.size();
  std::vector<size_t> taken(num_alternatives, 0);
  std::vector<float> others(num_alternatives);  // this pixel's alternatives that differ from the candidates before
  std::vector<size_t> other_index(num_alternatives);
  for (int r = 0; r < height; ++r) {
    for (int c = 0; c < width; ++c) {
      float& d = chosen.at(r, c);
      if (!(d > 0.0f)) d = 0.0f;
      int& count = (*counts)[static_cast<size_t>(r) * width + c];
      size_t num_others = 0;
      for (size_t a = 0; a < num_alternatives; ++a) {
        if (reference.alternatives[a] == nullptr) continue;
        const float d_alt = reference.alternatives[a]->at(r, c);
        if (!(d_alt > 0.0f) || d_alt == d) continue;
        if (std::find(others.begin(), others.begin() + num_others, d_alt) != others.begin() + num_others) continue;
        others[num_others] = d_alt;
        other_index[num_others++] = a;
      }
      if (num_others == 0) {
        count = CountAgreeing(checks, c, r, d, K_r, options, max_error_sq, enough);
        continue;
      }
      Agreement best_agreement = MeasureAgreement(checks, c, r, d, K_r, options, max_error_sq);
      size_t best = num_alternatives;  // none: the depth itself
      for (size_t k = 0; k < num_others; ++k) {
        const Agreement agreement = MeasureAgreement(checks, c, r, others[k], K_r, options, max_error_sq);
        if (agreement.BetterThan(best_agreement, options)) {
          best_agreement = agreement;
          best = k;
        }
      }
      count = best_agreement.count;
      if (best < num_alternatives) {
        d = others[best];
        ++taken[other_index[best]];
      }
    }
  }
  if (num_from_alternatives != nullptr) *num_from_alternatives = taken;
  return chosen;
}

// `chosen` with the depths of fewer than min_num_consistent agreeing sources set to 0.
MatFile KeepConsistent(const MatFile& chosen, const std::vector<int>& counts, int min_num_consistent,
                       size_t* num_kept) {
  MatFile filtered = chosen;
  size_t kept = 0;
  for (int r = 0; r < filtered.height(); ++r) {
    for (int c = 0; c < filtered.width(); ++c) {
      float& d = filtered.at(r, c);
      if (!(d > 0.0f)) continue;
      if (counts[static_cast<size_t>(r) * filtered.width() + c] < min_num_consistent) {
        d = 0.0f;
      } else {
        ++kept;
      }
    }
  }
  if (num_kept != nullptr) *num_kept = kept;
  return filtered;
}

}  // namespace

std::vector<int> CountConsistentViews(const CameraDepthMap& reference, const std::vector<CameraDepthMap>& sources,
                                      const ConsistencyOptions& options) {
  CameraDepthMap single = reference;
  single.alternatives.clear();
  std::vector<int> counts;
  ChooseAndCount(single, sources, options, std::numeric_limits<int>::max(), &counts, nullptr);
  return counts;
}

MatFile ChooseConsistentDepths(const CameraDepthMap& reference, const std::vector<CameraDepthMap>& sources,
                               const ConsistencyOptions& options, size_t* num_alternative) {
  std::vector<int> counts;
  std::vector<size_t> taken;
  MatFile chosen = ChooseAndCount(reference, sources, options, 1, &counts, &taken);
  if (num_alternative != nullptr) *num_alternative = std::accumulate(taken.begin(), taken.end(), size_t{0});
  return chosen;
}

MatFile FilterDepthMapGeometrically(const CameraDepthMap& reference, const std::vector<CameraDepthMap>& sources,
                                    const ConsistencyOptions& options, size_t* num_kept) {
  const int min_num_consistent = options.MinNumConsistent(sources.size());
  std::vector<int> counts;
  const MatFile chosen = ChooseAndCount(reference, sources, options, std::max(1, min_num_consistent), &counts, nullptr);
  return KeepConsistent(chosen, counts, min_num_consistent, num_kept);
}

GeometricFilterResult GeometricFilter(const Workspace& workspace, const GeometricFilterOptions& options) {
  options.Check();
  const auto start = std::chrono::steady_clock::now();
  const size_t num_views = workspace.views().size();
  std::vector<bool> has_depth(num_views, false);
  for (size_t i = 0; i < num_views; ++i) {
    has_depth[i] = fs::exists(workspace.DepthMapPath(workspace.view(i).name, options.input_type));
  }

  std::vector<size_t> references;
  if (options.image_names.empty()) {
    for (size_t i = 0; i < num_views; ++i) {
      if (has_depth[i]) references.push_back(i);
    }
    if (references.empty()) {
      throw std::runtime_error(workspace.path() + ": no " + options.input_type + " depth maps in " +
                               workspace.StereoPath() + "/depth_maps; run the stereo step first");
    }
  } else {
    for (const std::string& name : options.image_names) {
      const size_t index = workspace.ViewIndex(name);
      if (!has_depth[index]) {
        throw std::runtime_error(workspace.DepthMapPath(name, options.input_type) + ": depth map does not exist");
      }
      references.push_back(index);
    }
  }

  // Sources from patch-match.cfg (references it does not list get "__auto__, 20", COLMAP's default).
  std::map<size_t, PatchMatchEntry> entries;
  for (const PatchMatchEntry& entry : workspace.ReadPatchMatchEntries()) {
    entries[workspace.ViewIndex(entry.reference)] = entry;
  }
  std::map<size_t, std::vector<size_t>> sources_of;
  std::set<size_t> needed(references.begin(), references.end());
  for (const size_t ref : references) {
    PatchMatchEntry entry;
    if (entries.count(ref)) {
      entry = entries.at(ref);
    } else {
      entry.reference = workspace.view(ref).name;
    }
    std::vector<size_t>& sources = sources_of[ref];
    for (const ScoredView& source : SelectSourceViews(workspace, entry).sources) {
      if (!has_depth[source.view_index]) continue;
      if (options.max_num_source_views > 0 && sources.size() >= static_cast<size_t>(options.max_num_source_views)) {
        break;
      }
      sources.push_back(source.view_index);
      needed.insert(source.view_index);
    }
  }

  // Input depth maps, photometrically filtered in memory.
  std::map<size_t, MatFile> depths;
  // Per view, one map per entry of options.alternative_types, where it exists.
  std::map<size_t, std::vector<std::optional<MatFile>>> alternatives;
  std::map<size_t, size_t> num_input;
  for (const size_t index : needed) {
    const std::string& name = workspace.view(index).name;
    MatFile depth = ReadMatFile(workspace.DepthMapPath(name, options.input_type), 1);
    num_input[index] = CountValid(depth);
    const std::string confidence_path = workspace.ConfidenceMapPath(name);
    if (options.use_photometric_filter && options.photometric.Enabled() && fs::exists(confidence_path)) {
      ApplyPhotometricFilter(ReadMatFile(confidence_path), options.photometric, &depth, confidence_path);
    }
    std::vector<std::optional<MatFile>>& view_alternatives = alternatives[index];
    for (const std::string& type : options.alternative_types) {
      std::optional<MatFile>& alternative = view_alternatives.emplace_back();
      const std::string alternative_path = workspace.DepthMapPath(name, type);
      if (!fs::exists(alternative_path)) continue;
      alternative = ReadMatFile(alternative_path, 1);
      if (alternative->width() != depth.width() || alternative->height() != depth.height()) {
        throw std::runtime_error(alternative_path + ": depth map is " + std::to_string(alternative->width()) + "x" +
                                 std::to_string(alternative->height()) + " but " +
                                 workspace.DepthMapPath(name, options.input_type) + " is " +
                                 std::to_string(depth.width()) + "x" + std::to_string(depth.height()));
      }
    }
    depths.emplace(index, std::move(depth));
  }
  const auto alternatives_of = [&](size_t index) {
    std::vector<const MatFile*> maps;
    for (const std::optional<MatFile>& alternative : alternatives.at(index)) {
      maps.push_back(alternative ? &*alternative : nullptr);
    }
    return maps;
  };

  GeometricFilterResult result;
  result.views.resize(references.size());
  std::atomic<size_t> next{0};
  std::atomic<size_t> done{0};
  std::mutex mutex;
  std::exception_ptr error;
  const auto worker = [&]() {
    while (true) {
      const size_t job = next++;
      if (job >= references.size()) return;
      try {
        const size_t ref = references[job];
        const View& view = workspace.view(ref);
        const MatFile& ref_depth = depths.at(ref);
        CameraDepthMap reference{&ref_depth, view.ScaledTo(ref_depth.width(), ref_depth.height()),
                                 alternatives_of(ref)};
        std::vector<CameraDepthMap> sources;
        for (const size_t s : sources_of.at(ref)) {
          const MatFile& src_depth = depths.at(s);
          sources.push_back(
              {&src_depth, workspace.view(s).ScaledTo(src_depth.width(), src_depth.height()), alternatives_of(s)});
        }
        GeometricFilterViewResult& view_result = result.views[job];
        view_result.name = view.name;
        view_result.num_sources = sources.size();
        view_result.num_input = num_input.at(ref);
        view_result.num_after_photometric = CountValid(ref_depth);
        std::vector<int> counts;
        const int min_num_consistent = options.consistency.MinNumConsistent(sources.size());
        const MatFile chosen = ChooseAndCount(reference, sources, options.consistency, std::max(1, min_num_consistent),
                                              &counts, &view_result.num_from_alternatives);
        view_result.num_alternative = std::accumulate(view_result.num_from_alternatives.begin(),
                                                      view_result.num_from_alternatives.end(), size_t{0});
        const bool has_alternative = std::any_of(reference.alternatives.begin(), reference.alternatives.end(),
                                                 [](const MatFile* map) { return map != nullptr; });
        const MatFile filtered = KeepConsistent(chosen, counts, min_num_consistent, &view_result.num_kept);

        // Normals of the input type, computed from the unfiltered input depth when missing (or when asked to);
        // with an alternative, from the chosen depths (unfiltered, so that the kept pixels have whole windows).
        const std::string input_depth_path = workspace.DepthMapPath(view.name, options.input_type);
        const std::string input_normal_path = workspace.NormalMapPath(view.name, options.input_type);
        MatFile normals;
        if (has_alternative) {
          normals = ComputeNormalMap(chosen, reference.camera.K, options.normals);
        } else if (!options.recompute_normals && fs::exists(input_normal_path)) {
          normals = ReadMatFile(input_normal_path, 3);
        } else {
          const MatFile raw = ReadMatFile(input_depth_path, 1);
          normals = ComputeNormalMap(raw, reference.camera.K, options.normals);
          WriteMatFile(input_normal_path, normals);
        }
        if (normals.width() != filtered.width() || normals.height() != filtered.height()) {
          throw std::runtime_error(input_normal_path + ": normal map is " + std::to_string(normals.width()) + "x" +
                                   std::to_string(normals.height()) + " but the depth map is " +
                                   std::to_string(filtered.width()) + "x" + std::to_string(filtered.height()));
        }
        MaskNormalMap(filtered, &normals);
        // The depth map goes last, as the photometric ones do: a write that fails (a full disk) leaves the view
        // without a geometric depth map, never with a new one beside an old or missing normal map.
        const std::string output_depth_path = workspace.DepthMapPath(view.name, options.output_type);
        fs::remove(output_depth_path);
        WriteMatFile(workspace.NormalMapPath(view.name, options.output_type), normals);
        WriteMatFile(output_depth_path, filtered);
        if (options.verbose) {
          std::lock_guard<std::mutex> lock(mutex);
          const size_t finished = ++done;
          std::cout << "Geometric filter: view " << finished << " / " << references.size() << " for " << view.name
                    << " (" << view_result.num_sources << " sources): kept " << view_result.num_kept << " of "
                    << view_result.num_input << " depths";
          for (size_t a = 0; a < options.alternative_types.size(); ++a) {
            if (reference.alternatives[a] == nullptr) continue;
            std::cout << ", " << view_result.num_from_alternatives[a] << " from " << options.alternative_types[a];
          }
          std::cout << std::endl;
        }
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex);
        if (!error) error = std::current_exception();
        next = references.size();
        return;
      }
    }
  };
  const int hardware = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int num_threads = std::max(
      1, std::min(options.num_threads > 0 ? options.num_threads : hardware, static_cast<int>(references.size())));
  std::vector<std::thread> threads;
  for (int i = 1; i < num_threads; ++i) threads.emplace_back(worker);
  worker();
  for (std::thread& thread : threads) thread.join();
  if (error) std::rethrow_exception(error);

  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::sort(result.views.begin(), result.views.end(),
            [&](const GeometricFilterViewResult& a, const GeometricFilterViewResult& b) {
              return workspace.ViewIndex(a.name) < workspace.ViewIndex(b.name);
            });
  // Last, so that a record always describes maps that were all written.
  std::string record = GeometricFilterRecord(options);
  for (const GeometricFilterViewResult& view : result.views) {
    record +=
        "view=" + view.name + "\ninput=" + FilterInputDigest(workspace, options, view.name) + " " + view.name + "\n";
  }
  WriteFileAtomically(FilterRecordPath(workspace, options.output_type), record);
  return result;
}

}  // namespace mvs
