// SPDX-License-Identifier: BSD-3-Clause
#include "pointmvsnet/methods/semi_global_aggregation.h"

#include <opencv2/core/utility.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace mvs {

void SemiGlobalOptions::Check() const {
  if (num_paths != 4 && num_paths != 8) throw std::invalid_argument("SemiGlobalOptions: num_paths must be 4 or 8");
  if (!(small_penalty >= 0)) throw std::invalid_argument("SemiGlobalOptions: small_penalty must be >= 0");
  if (!(large_penalty >= small_penalty))
    throw std::invalid_argument("SemiGlobalOptions: large_penalty must be >= small_penalty");
  if (!(edge_gray_levels > 0)) throw std::invalid_argument("SemiGlobalOptions: edge_gray_levels must be > 0");
}

namespace {

// One step along a path: out[d] = cost[d] + min(prev[d], prev[d -+ 1] + p1, min(prev) + p2) - min(prev). The
// subtraction keeps the sums bounded along long paths without changing any pixel's winner.
void PathStep(const float* cost, const float* prev, float* out, int planes, float p1, float p2) {
  const float min_prev = *std::min_element(prev, prev + planes);
  const float jump = min_prev + p2;
  for (int d = 0; d < planes; ++d) {
    float best = prev[d];
    if (d > 0) best = std::min(best, prev[d - 1] + p1);
    if (d + 1 < planes) best = std::min(best, prev[d + 1] + p1);
    out[d] = cost[d] + std::min(best, jump) - min_prev;
  }
}

}  // namespace

std::vector<cv::Mat> AggregateSemiGlobally(const std::vector<cv::Mat>& costs, const cv::Mat& guide,
                                           const SemiGlobalOptions& options) {
  options.Check();
  if (costs.empty()) throw std::invalid_argument("AggregateSemiGlobally: no planes");
  const cv::Size size = costs.front().size();
  for (const cv::Mat& plane : costs) {
    if (plane.size() != size || plane.type() != CV_32F)
      throw std::invalid_argument("AggregateSemiGlobally: every plane must be CV_32F of one size");
  }
  if (guide.size() != size || guide.type() != CV_32F)
    throw std::invalid_argument("AggregateSemiGlobally: the guide must be CV_32F of the planes' size");
  const int planes = static_cast<int>(costs.size());
  const int width = size.width, height = size.height;
  const size_t pixels = static_cast<size_t>(width) * height;

  // Pixel-major copies: a path step reads and writes one pixel's planes contiguously.
  std::vector<float> cost(pixels * planes), sum(pixels * planes, 0.0f);
  cv::parallel_for_(cv::Range(0, height), [&](const cv::Range& rows) {
    for (int r = rows.start; r < rows.end; ++r)
      for (int d = 0; d < planes; ++d) {
        const float* row = costs[d].ptr<float>(r);
        for (int c = 0; c < width; ++c) cost[(static_cast<size_t>(r) * width + c) * planes + d] = row[c];
      }
  });
  const float p1 = static_cast<float>(options.small_penalty);
  const float p2 = static_cast<float>(options.large_penalty);
  const float edge = static_cast<float>(options.edge_gray_levels);
  const auto large_penalty = [&](int r, int c, int pr, int pc) {
    const float step = std::abs(guide.at<float>(r, c) - guide.at<float>(pr, pc));
    return std::max(p1, p2 / (1.0f + step / edge));
  };
  const auto add = [&](size_t pixel, const float* path) {
    float* target = &sum[pixel * planes];
    for (int d = 0; d < planes; ++d) target[d] += path[d];
  };

  // Paths along rows: each row is independent.
  for (const int dc : {1, -1}) {
    cv::parallel_for_(cv::Range(0, height), [&](const cv::Range& rows) {
      std::vector<float> prev(planes), current(planes);
      for (int r = rows.start; r < rows.end; ++r) {
        const int first = dc > 0 ? 0 : width - 1;
        const size_t start = static_cast<size_t>(r) * width + first;
        std::copy_n(&cost[start * planes], planes, prev.data());
        add(start, prev.data());
        for (int c = first + dc; c >= 0 && c < width; c += dc) {
          const size_t pixel = static_cast<size_t>(r) * width + c;
          PathStep(&cost[pixel * planes], prev.data(), current.data(), planes, p1, large_penalty(r, c, r, c - dc));
          add(pixel, current.data());
          std::swap(prev, current);
        }
      }
    });
  }
  // Paths that go down or up (straight or diagonal): row after row, each row's pixels in parallel, each reading
  // its predecessor in the row before.
  std::vector<std::pair<int, int>> steps = {{1, 0}, {-1, 0}};
  if (options.num_paths == 8) steps.insert(steps.end(), {{1, 1}, {1, -1}, {-1, 1}, {-1, -1}});
  std::vector<float> prev_row(static_cast<size_t>(width) * planes), current_row(prev_row.size());
  for (const auto& [dr, dc] : steps) {
    const int first_row = dr > 0 ? 0 : height - 1;
    for (int c = 0; c < width; ++c) {
      const size_t pixel = static_cast<size_t>(first_row) * width + c;
      std::copy_n(&cost[pixel * planes], planes, &prev_row[static_cast<size_t>(c) * planes]);
      add(pixel, &prev_row[static_cast<size_t>(c) * planes]);
    }
    for (int r = first_row + dr; r >= 0 && r < height; r += dr) {
      cv::parallel_for_(cv::Range(0, width), [&](const cv::Range& columns) {
        for (int c = columns.start; c < columns.end; ++c) {
          const size_t pixel = static_cast<size_t>(r) * width + c;
          float* out = &current_row[static_cast<size_t>(c) * planes];
          const int pc = c - dc;
          if (pc < 0 || pc >= width) {  // the path enters the image here
            std::copy_n(&cost[pixel * planes], planes, out);
          } else {
            PathStep(&cost[pixel * planes], &prev_row[static_cast<size_t>(pc) * planes], out, planes, p1,
                     large_penalty(r, c, r - dr, pc));
          }
          add(pixel, out);
        }
      });
      std::swap(prev_row, current_row);
    }
  }

  std::vector<float>().swap(cost);
  std::vector<cv::Mat> aggregated(planes);
  for (cv::Mat& plane : aggregated) plane.create(size, CV_32F);
  const float scale = 1.0f / options.num_paths;
  cv::parallel_for_(cv::Range(0, height), [&](const cv::Range& rows) {
    for (int r = rows.start; r < rows.end; ++r)
      for (int d = 0; d < planes; ++d) {
        float* row = aggregated[d].ptr<float>(r);
        for (int c = 0; c < width; ++c) row[c] = scale * sum[(static_cast<size_t>(r) * width + c) * planes + d];
      }
  });
  return aggregated;
}

}  // namespace mvs
