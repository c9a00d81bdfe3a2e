// SPDX-License-Identifier: BSD-3-Clause
#include "evaluation/miss_budget.h"

#include "evaluation/depth_metrics.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

namespace mvs {

void MissBudgetOptions::Check() const {
  if (!(tolerance > 0) || !(edge_jump > 0) || !(coarse_reach > 0) || edge_radius < 0)
    throw std::invalid_argument(
        "MissBudgetOptions: tolerance, edge_jump and coarse_reach must be > 0, "
        "edge_radius >= 0");
}

std::string MissBudget::ClassName(Class c) {
  switch (c) {
    case kUnseen:
      return "no source sees them";
    case kEdge:
      return "at a depth edge";
    case kCoarseOff:
      return "coarse stage off beyond the refinement's reach";
    case kSeenBySome:
      return "seen by some of the sources";
    case kSeenByAll:
      return "seen by every source";
    default:
      return "?";
  }
}

MissBudget::MissBudget(const MissBudgetOptions& options) : options_(options) { options_.Check(); }

void MissBudget::Add(int w, int h, const std::vector<float>& depth, const std::vector<float>& coarse,
                     const cv::Mat& truth, const cv::Mat& seen, const cv::Mat& all_seen, double depth_min,
                     double depth_max) {
  const size_t n = static_cast<size_t>(w) * h;
  if (depth.size() != n || coarse.size() != n)
    throw std::invalid_argument("MissBudget: the depth and coarse maps must have w * h values");
  for (const cv::Mat* map : {&truth, &seen, &all_seen})
    if (map->empty() || map->type() != CV_32F || map->size() != truth.size())
      throw std::invalid_argument("MissBudget: the truths must be CV_32F maps of one size");
  if (!(depth_max > depth_min)) throw std::invalid_argument("MissBudget: depth_max must exceed depth_min");
  // The truths on the map's grid.
  const int H = truth.rows, W = truth.cols;
  cv::Mat g(h, w, CV_32F), s(h, w, CV_32F), a(h, w, CV_32F);
  for (int r = 0; r < h; ++r) {
    const int gr = TruthIndex(r, h, H);
    for (int c = 0; c < w; ++c) {
      const int gc = TruthIndex(c, w, W);
      g.at<float>(r, c) = truth.at<float>(gr, gc);
      s.at<float>(r, c) = seen.at<float>(gr, gc);
      a.at<float>(r, c) = all_seen.at<float>(gr, gc);
    }
  }
  const double range = depth_max - depth_min;
  const int radius = options_.edge_radius;
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c) {
      const float truth_depth = g.at<float>(r, c);
      if (!(truth_depth > 0)) continue;
      ++num_valid_;
      bool edge = false;
      for (int dr = -radius; dr <= radius && !edge; ++dr)
        for (int dc = -radius; dc <= radius && !edge; ++dc) {
          // Beyond the map's border the border pixel stands in.
          const int nr = std::clamp(r + dr, 0, h - 1), nc = std::clamp(c + dc, 0, w - 1);
          edge = std::abs(g.at<float>(nr, nc) - truth_depth) > options_.edge_jump * truth_depth;
        }
      const size_t i = static_cast<size_t>(r) * w + c;
      Class kind = kSeenByAll;
      if (!(s.at<float>(r, c) > 0))
        kind = kUnseen;
      else if (edge)
        kind = kEdge;
      else if (!(std::abs(coarse[i] - truth_depth) <= options_.coarse_reach * range))
        kind = kCoarseOff;
      else if (!(a.at<float>(r, c) > 0))
        kind = kSeenBySome;
      ++pixels_[kind];
      const float d = depth[i];
      if (!(d > 0) || !(std::abs(d - truth_depth) < options_.tolerance * truth_depth)) ++misses_[kind];
    }
}

std::string MissBudget::Table() const {
  std::ostringstream out;
  out << "| pixels | share | miss rate (not within " << 100 * options_.tolerance
      << " %) | misses, share of all pixels |\n|---|---:|---:|---:|\n";
  const double all = std::max<size_t>(1, num_valid_);
  size_t total_misses = 0;
  char line[256];
  for (int k = 0; k < kNumClasses; ++k) {
    const Class c = static_cast<Class>(k);
    total_misses += misses_[k];
    std::snprintf(line, sizeof(line), "| %s | %.1f %% | %.1f %% | %.1f %% |\n", ClassName(c).c_str(),
                  100.0 * pixels_[k] / all, pixels_[k] ? 100.0 * misses_[k] / pixels_[k] : 0.0,
                  100.0 * misses_[k] / all);
    out << line;
  }
  std::snprintf(line, sizeof(line), "| all | 100.0 %% | %.1f %% | %.1f %% |\n", 100.0 * total_misses / all,
                100.0 * total_misses / all);
  out << line;
  return out.str();
}

}  // namespace mvs
