// SPDX-License-Identifier: BSD-3-Clause
// Where a depth map misses: each valid ground-truth pixel goes to the first class that holds (no source sees
// it, a depth edge, the coarse stage off beyond the refinement's reach, seen by some sources, seen by every
// source), and each class counts its pixels and those not within the tolerance. The shares of misses add up to
// the map's miss rate, so they say which failure a change has to remove to reach a goal.
#pragma once

#include <opencv2/core.hpp>

#include <array>
#include <string>
#include <vector>

namespace mvs {

struct MissBudgetOptions {
  double tolerance = 0.01;     // a miss: |d - g| >= tolerance * g, or no depth
  double edge_jump = 0.05;     // a depth edge: a neighbour's truth differs by more than this * g ...
  int edge_radius = 2;         // ... within this many map pixels (a missing truth counts as a jump)
  double coarse_reach = 0.05;  // coarse off: |coarse - g| > this fraction of the depth range

  void Check() const;
};

class MissBudget {
 public:
  enum Class { kUnseen, kEdge, kCoarseOff, kSeenBySome, kSeenByAll, kNumClasses };
  static std::string ClassName(Class c);

  explicit MissBudget(const MissBudgetOptions& options = {});
  // `depth` and `coarse`: w x h maps, row-major (coarse already at the map's grid). The truths are CV_32F at
  // any size (> 0 valid), sampled as DepthErrorAccumulator samples them (TruthIndex): `seen` is the truth
  // where some source sees it, `all_seen` where every one does.
  void Add(int w, int h, const std::vector<float>& depth, const std::vector<float>& coarse, const cv::Mat& truth,
           const cv::Mat& seen, const cv::Mat& all_seen, double depth_min, double depth_max);

  size_t num_valid() const { return num_valid_; }
  size_t pixels(Class c) const { return pixels_[c]; }
  size_t misses(Class c) const { return misses_[c]; }
  // Markdown table: class, share of the pixels, miss rate, misses as a share of all pixels; a total row.
  std::string Table() const;

 private:
  MissBudgetOptions options_;
  size_t num_valid_ = 0;
  std::array<size_t, kNumClasses> pixels_{}, misses_{};
};

}  // namespace mvs
