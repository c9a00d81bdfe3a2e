// SPDX-License-Identifier: BSD-3-Clause
#include "pointmvsnet/methods/plane_sweep_stereo.h"

#include <Eigen/Dense>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace mvs {

cv::Mat GrayFloatImage(const cv::Mat& image) {
  if (image.empty()) throw std::invalid_argument("stereo: empty image");
  cv::Mat gray;
  if (image.channels() == 3)
    cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
  else if (image.channels() == 4)
    cv::cvtColor(image, gray, cv::COLOR_BGRA2GRAY);
  else
    gray = image;
  cv::Mat result;
  gray.convertTo(result, CV_32F);
  return result;
}

cv::Mat WindowMean(const cv::Mat& image, int radius) {
  cv::Mat mean;
  cv::boxFilter(image, mean, CV_32F, cv::Size(2 * radius + 1, 2 * radius + 1), cv::Point(-1, -1), true,
                cv::BORDER_REFLECT);
  return mean;
}

cv::Mat WindowVariance(const cv::Mat& image, const cv::Mat& mean, int radius) {
  cv::Mat variance = WindowMean(image.mul(image), radius) - mean.mul(mean);
  cv::max(variance, 0.0, variance);  // rounding can make a flat window's variance slightly negative
  return variance;
}

cv::Mat WindowNccOfProducts(const cv::Mat& reference_mean, const cv::Mat& reference_variance, const cv::Mat& warped,
                            const cv::Mat& warped_squared, const cv::Mat& reference_times_warped, int radius) {
  const cv::Mat warped_mean = WindowMean(warped, radius);
  cv::Mat warped_variance = WindowMean(warped_squared, radius) - warped_mean.mul(warped_mean);
  cv::max(warped_variance, 0.0, warped_variance);  // as WindowVariance
  const cv::Mat covariance = WindowMean(reference_times_warped, radius) - reference_mean.mul(warped_mean);
  cv::Mat denominator;
  cv::sqrt(reference_variance.mul(warped_variance) + 1e-3f, denominator);
  return covariance / denominator;
}

cv::Mat WindowNcc(const cv::Mat& reference, const cv::Mat& reference_mean, const cv::Mat& reference_variance,
                  const cv::Mat& warped, int radius) {
  return WindowNccOfProducts(reference_mean, reference_variance, warped, warped.mul(warped), reference.mul(warped),
                             radius);
}

cv::Mat WindowNccWhereSeen(const cv::Mat& reference, const cv::Mat& reference_mean, const cv::Mat& reference_variance,
                           const cv::Mat& warped, const cv::Mat& seen, int radius, float outside) {
  cv::Mat ncc = WindowNcc(reference, reference_mean, reference_variance, warped, radius);
  const cv::Mat window_seen = WindowMean(seen, radius);
  for (int r = 0; r < ncc.rows; ++r) {
    const float* seen_row = window_seen.ptr<float>(r);
    float* ncc_row = ncc.ptr<float>(r);
    for (int c = 0; c < ncc.cols; ++c)
      if (!(seen_row[c] > 0.999f)) ncc_row[c] = outside;
  }
  return ncc;
}

SeenRuns SeenRuns::FromHomography(const cv::Matx33d& H, cv::Size source_size, cv::Size reference_size) {
  SeenRuns runs;
  runs.width = reference_size.width;
  runs.first.assign(reference_size.height, reference_size.width);
  runs.last.assign(reference_size.height, -1);
  const int max_column = reference_size.width - 1;
  for (int r = 0; r < reference_size.height; ++r) {
    // The pixel test, as warpPerspective computes it: the reciprocal of w, then round to nearest.
    const auto seen = [&](int c) {
      const double w = H(2, 0) * c + H(2, 1) * r + H(2, 2);
      if (!(w > 0)) return false;
      const double inverse = 1.0 / w;
      const double x = (H(0, 0) * c + H(0, 1) * r + H(0, 2)) * inverse;
      const double y = (H(1, 0) * c + H(1, 1) * r + H(1, 2)) * inverse;
      if (!(std::abs(x) < 1e9 && std::abs(y) < 1e9)) return false;
      const long column = std::lrint(x), row = std::lrint(y);
      return column >= 0 && column < source_size.width && row >= 0 && row < source_size.height;
    };
    // On the row, w, w x and w y are linear in c: each bound is a half-line (w > 0 multiplies through).
    double low = 0, high = max_column;
    const auto bound = [&](double slope, double offset) {  // slope * c + offset >= 0
      if (slope > 0)
        low = std::max(low, -offset / slope);
      else if (slope < 0)
        high = std::min(high, -offset / slope);
      else if (offset < 0)
        high = -1;
    };
    const double w_slope = H(2, 0), w_offset = H(2, 1) * r + H(2, 2);
    bound(w_slope, w_offset);
    for (int axis = 0; axis < 2; ++axis) {
      const double slope = H(axis, 0), offset = H(axis, 1) * r + H(axis, 2);
      const double size = axis == 0 ? source_size.width : source_size.height;
      bound(slope + 0.5 * w_slope, offset + 0.5 * w_offset);                    // x >= -0.5
      bound((size - 0.5) * w_slope - slope, (size - 0.5) * w_offset - offset);  // x <= size - 0.5
    }
    if (!(low <= high + 2)) continue;
    // The real interval's ends, then pixel by pixel to the exact test (a pixel or two at most).
    int first = std::clamp(static_cast<int>(std::ceil(low)), 0, max_column);
    int last = std::clamp(static_cast<int>(std::floor(high)), 0, max_column);
    if (first > last) std::swap(first, last);
    while (first <= last && !seen(first)) ++first;
    if (first > last) {
      // The run may be shorter than the rounding's slack: look around the interval.
      const int from = std::clamp(static_cast<int>(std::floor(low)) - 2, 0, max_column);
      const int to = std::clamp(static_cast<int>(std::ceil(high)) + 2, 0, max_column);
      first = from;
      while (first <= to && !seen(first)) ++first;
      if (first > to) continue;
      last = first;
    }
    while (first > 0 && seen(first - 1)) --first;
    while (last < max_column && seen(last + 1)) ++last;
    while (last > first && !seen(last)) --last;
    runs.first[r] = first;
    runs.last[r] = last;
  }
  return runs;
}

cv::Mat WindowNccWhereSeen(const cv::Mat& reference, const cv::Mat& reference_mean, const cv::Mat& reference_variance,
                           const cv::Mat& warped, const SeenRuns& seen, int radius, float outside) {
  cv::Mat ncc = WindowNcc(reference, reference_mean, reference_variance, warped, radius);
  for (int r = 0; r < ncc.rows; ++r) {
    float* ncc_row = ncc.ptr<float>(r);
    for (int c = 0; c < ncc.cols; ++c)
      if (!seen.WindowInside(r, c, radius)) ncc_row[c] = outside;
  }
  return ncc;
}

void PlaneSweepOptions::Check() const {
  if (num_planes < 2) throw std::invalid_argument("PlaneSweepOptions: num_planes must be >= 2");
  if (window_radius < 1 && window_radius != -1) {
    throw std::invalid_argument("PlaneSweepOptions: window_radius must be -1 (scaled with the image) or >= 1");
  }
  if (!(window_share > 0 && window_share < 0.5)) {
    throw std::invalid_argument("PlaneSweepOptions: window_share must be in (0, 0.5)");
  }
  if (min_texture_sigma < 0) throw std::invalid_argument("PlaneSweepOptions: min_texture_sigma must be >= 0");
  // The confidence sums exp(NCC / temperature) in doubles: at 0.01, at most e^100 a plane.
  if (!(confidence_temperature >= 0.01))
    throw std::invalid_argument("PlaneSweepOptions: confidence_temperature must be >= 0.01");
  if (semi_global) semi_global_options.Check();
}

int PlaneSweepOptions::WindowRadiusFor(const cv::Size& image_size) const {
  if (window_radius != -1) return window_radius;
  const double side = window_share * std::max(image_size.width, image_size.height);
  return std::max(2, static_cast<int>(std::lround((side - 1) / 2)));  // NCC over 3x3 pixels is mostly noise
}

std::string PlaneSweepOptions::WindowDescription() const {
  if (window_radius != -1) {
    const std::string side = std::to_string(2 * window_radius + 1);
    return side + "x" + side + " windows";
  }
  std::ostringstream share;
  share << 100 * window_share;
  return "windows of " + share.str() + " % of the image's side";
}

std::vector<double> PlaneSweepDepths(double depth_min, double depth_max, const PlaneSweepOptions& options) {
  if (!(depth_min > 0 && depth_max > depth_min))
    throw std::invalid_argument("PlaneSweepStereo: the depth range must satisfy 0 < min < max");
  std::vector<double> depths(options.num_planes);
  for (int i = 0; i < options.num_planes; ++i) {
    const double f = static_cast<double>(i) / (options.num_planes - 1);
    depths[i] = options.inverse_depth ? 1.0 / (1.0 / depth_min + f * (1.0 / depth_max - 1.0 / depth_min))
                                      : depth_min + f * (depth_max - depth_min);
  }
  return depths;
}

namespace {

// Winner-take-all over one window's NCC curves, fed plane by plane in plane order, so that no cost volume has to
// be held: per pixel it keeps the best plane so far and the NCC on either side of it (for the sub-plane parabola)
// and the softmax's sum (for the confidence). With a choice (the semi-global aggregate) the plane is the
// choice's best, and the parabola, the confidence and best_ncc are those of the NCC curve around it: the
// aggregate's own curve is biased towards whole planes, which would terrace slanted surfaces.
class WinnerFold {
 public:
  WinnerFold(const cv::Size& size, double temperature) : size_(size), inverse_temperature_(1.0 / temperature) {
    const size_t pixels = static_cast<size_t>(size.area());
    best_choice_.assign(pixels, -std::numeric_limits<float>::infinity());
    max_ncc_.assign(pixels, -std::numeric_limits<float>::infinity());
    before_best_.assign(pixels, kNone);
    at_best_.assign(pixels, kNone);
    after_best_.assign(pixels, kNone);
    previous_.assign(pixels, kNone);
    best_plane_.assign(pixels, -1);
    softmax_sum_.assign(pixels, 0.0);
  }

  // Plane `d` (the next in order) of rows [row_begin, row_end): its NCC, and the choice's value (nullptr: the NCC).
  void Add(int d, const cv::Mat& ncc, const cv::Mat* choice, int row_begin, int row_end) {
    for (int r = row_begin; r < row_end; ++r) {
      const float* ncc_row = ncc.ptr<float>(r);
      const float* choice_row = choice != nullptr ? choice->ptr<float>(r) : ncc_row;
      const size_t first = static_cast<size_t>(r) * size_.width;
      for (int c = 0; c < size_.width; ++c) {
        const size_t i = first + c;
        const float value = ncc_row[c];
        softmax_sum_[i] += std::exp(value * inverse_temperature_);
        max_ncc_[i] = std::max(max_ncc_[i], value);
        if (best_plane_[i] == d - 1) after_best_[i] = value;
        if (choice_row[c] > best_choice_[i]) {  // strictly: the first of equal planes wins
          best_choice_[i] = choice_row[c];
          best_plane_[i] = d;
          before_best_[i] = previous_[i];
          at_best_[i] = value;
          after_best_[i] = kNone;
        }
        previous_[i] = value;
      }
    }
  }

  PlaneSweepResult Finish(const cv::Mat& ref_var, const std::vector<double>& depths,
                          const PlaneSweepOptions& options) const {
    const int planes = static_cast<int>(depths.size());
    PlaneSweepResult result;
    result.depth = cv::Mat::zeros(size_, CV_32F);
    result.confidence = cv::Mat::zeros(size_, CV_32F);
    result.best_ncc = cv::Mat(size_, CV_32F, cv::Scalar(-1.0f));
    const float min_variance = static_cast<float>(options.min_texture_sigma * options.min_texture_sigma);
    cv::parallel_for_(cv::Range(0, size_.height), [&](const cv::Range& rows) {
      for (int r = rows.start; r < rows.end; ++r) {
        for (int c = 0; c < size_.width; ++c) {
          const size_t i = static_cast<size_t>(r) * size_.width + c;
          if (max_ncc_[i] <= -1.0f) continue;  // no source saw the window at any plane
          const int best = best_plane_[i];
          const float value = at_best_[i];
          result.best_ncc.at<float>(r, c) = value;
          if (value <= -1.0f || value < options.min_ncc || ref_var.at<float>(r, c) < min_variance) continue;
          double mass = std::exp(value * inverse_temperature_);
          if (best > 0) mass += std::exp(before_best_[i] * inverse_temperature_);
          if (best < planes - 1) mass += std::exp(after_best_[i] * inverse_temperature_);
          result.confidence.at<float>(r, c) = static_cast<float>(mass / softmax_sum_[i]);
          // Parabola through the winner and its neighbours, in plane-index units.
          double offset = 0;
          if (best > 0 && best < planes - 1) {
            const double a = before_best_[i], b = value, n = after_best_[i];
            const double curvature = a - 2 * b + n;
            if (curvature < 0) offset = std::clamp(0.5 * (a - n) / curvature, -0.5, 0.5);
          }
          const double position = best + offset;
          const int lo = std::clamp(static_cast<int>(std::floor(position)), 0, planes - 2);
          const double f = position - lo;
          result.depth.at<float>(r, c) =
              static_cast<float>(options.inverse_depth ? 1.0 / ((1 - f) / depths[lo] + f / depths[lo + 1])
                                                       : (1 - f) * depths[lo] + f * depths[lo + 1]);
        }
      }
    });
    return result;
  }

  static size_t BytesPerPixel() { return 6 * sizeof(float) + sizeof(int) + sizeof(double); }

 private:
  static constexpr float kNone = -1.0f;
  cv::Size size_;
  double inverse_temperature_;
  std::vector<float> best_choice_, max_ncc_, before_best_, at_best_, after_best_, previous_;
  std::vector<int> best_plane_;
  std::vector<double> softmax_sum_;  // sum of exp(NCC / temperature): at most planes * e^(1 / 0.01), in range
};

// The NCC volume's semi-global aggregate (AggregateSemiGlobally of the costs (1 - NCC) / 2; where no source saw a
// window the worst cost, 1), as 1 - 2 cost, so that it reads as NCC: higher is better.
std::vector<cv::Mat> AggregateNccSemiGlobally(const std::vector<cv::Mat>& ncc_of_plane, const cv::Mat& reference,
                                              const SemiGlobalOptions& options) {
  std::vector<cv::Mat> costs(ncc_of_plane.size());
  for (size_t d = 0; d < costs.size(); ++d) costs[d] = (1.0f - ncc_of_plane[d]) * 0.5f;
  std::vector<cv::Mat> aggregated = AggregateSemiGlobally(costs, reference, options);
  costs.clear();
  for (cv::Mat& plane : aggregated) plane = 1.0f - plane * 2.0f;
  return aggregated;
}

}  // namespace

// Planes swept at once between two folds: enough tasks for every thread, and few maps held on many cores.
int PlanesPerBatch() { return std::clamp(4 * cv::getNumThreads(), 4, 16); }

size_t PlaneSweepPassBytes(const cv::Size& size, const PlaneSweepOptions& options, size_t num_windows) {
  const size_t map = static_cast<size_t>(size.area()) * sizeof(float);
  if (!(options.semi_global || options.hold_cost_volumes)) {
    return num_windows * (PlanesPerBatch() * map + size.area() * WinnerFold::BytesPerPixel());
  }
  // Every window's volume; the semi-global aggregation of one of them adds its costs, a pixel-major copy and
  // sum, and the aggregate.
  const size_t volume = static_cast<size_t>(options.num_planes) * map;
  return num_windows * volume + (options.semi_global ? 4 * volume : 0) + size.area() * WinnerFold::BytesPerPixel();
}

PlaneSweepResult PlaneSweepStereo(const InputView& reference, const std::vector<InputView>& sources, double depth_min,
                                  double depth_max, const PlaneSweepOptions& options) {
  options.Check();
  const int radius = options.WindowRadiusFor(reference.image.size());
  return PlaneSweepStereoWindows(reference, sources, depth_min, depth_max, options, {radius}).front();
}

std::vector<PlaneSweepResult> PlaneSweepStereoWindows(const InputView& reference, const std::vector<InputView>& sources,
                                                      double depth_min, double depth_max,
                                                      const PlaneSweepOptions& options,
                                                      const std::vector<int>& window_radii) {
  options.Check();
  if (sources.empty()) throw std::invalid_argument("PlaneSweepStereo: need at least one source view");
  if (window_radii.empty()) throw std::invalid_argument("PlaneSweepStereo: need at least one window");
  for (const int radius : window_radii) {
    if (radius < 1) throw std::invalid_argument("PlaneSweepStereo: window radii must be >= 1");
  }
  const std::vector<double> depths = PlaneSweepDepths(depth_min, depth_max, options);
  const cv::Mat ref = GrayFloatImage(reference.image);
  const cv::Size size = ref.size();
  const size_t num_windows = window_radii.size();
  std::vector<cv::Mat> ref_mean(num_windows), ref_var(num_windows);
  for (size_t k = 0; k < num_windows; ++k) {
    ref_mean[k] = WindowMean(ref, window_radii[k]);
    ref_var[k] = WindowVariance(ref, ref_mean[k], window_radii[k]);
  }

  std::vector<cv::Mat> source_gray;
  for (const InputView& source : sources) source_gray.push_back(GrayFloatImage(source.image));

  // Each plane's mean NCC of window k over the sources that see the whole window at it (-1 where none does). The
  // warps are shared by the windows; only the box sums differ. Planes are swept in batches, each plane one task
  // on OpenCV's threads (the OpenCV calls inside then run serially), and each batch is folded into the winners in
  // plane order; only with hold_cost_volumes or the semi-global aggregation are all planes' maps kept.
  const int planes = static_cast<int>(depths.size());
  const bool hold_volumes = options.semi_global || options.hold_cost_volumes;
  const int batch = hold_volumes ? planes : PlanesPerBatch();
  std::vector<std::vector<cv::Mat>> ncc_of_plane(num_windows, std::vector<cv::Mat>(hold_volumes ? planes : batch));
  std::vector<WinnerFold> folds;
  for (size_t k = 0; k < num_windows; ++k) folds.emplace_back(size, options.confidence_temperature);
  const Eigen::Matrix3d K_ref_inv = reference.K.inverse();
  const auto sweep_plane = [&](int d, int slot) {
    std::vector<cv::Mat> sum(num_windows), count(num_windows);
    for (size_t k = 0; k < num_windows; ++k) {
      sum[k] = cv::Mat::zeros(size, CV_32F);
      count[k] = cv::Mat::zeros(size, CV_32F);
    }
    for (size_t s = 0; s < sources.size(); ++s) {
      const InputView& source = sources[s];
      // X_src = R_rel X_ref + t_rel; on the plane z_ref = depth: X_src = (R_rel + t_rel [0 0 1] / depth) X_ref.
      const Eigen::Matrix3d R_rel = source.R * reference.R.transpose();
      const Eigen::Vector3d t_rel = source.t - R_rel * reference.t;
      const Eigen::Matrix3d H = source.K * (R_rel + t_rel * Eigen::RowVector3d(0, 0, 1) / depths[d]) *
                                K_ref_inv;  // ref pixel -> source pixel
      cv::Matx33d M;
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) M(r, c) = H(r, c);
      cv::Mat warped;
      cv::warpPerspective(source_gray[s], warped, M, size, cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_CONSTANT,
                          0);
      // Points behind the source camera map through the homography too: they are not seen.
      const SeenRuns seen_runs = SeenRuns::FromHomography(M, source_gray[s].size(), size);
      // The pixel products once for every window size.
      const cv::Mat warped_squared = warped.mul(warped), ref_times_warped = ref.mul(warped);
      for (size_t k = 0; k < num_windows; ++k) {
        const int radius = window_radii[k];
        const cv::Mat ncc =
            WindowNccOfProducts(ref_mean[k], ref_var[k], warped, warped_squared, ref_times_warped, radius);
        // Only where every pixel of the window is inside the source image.
        for (int r = 0; r < size.height; ++r) {
          const float* ncc_row = ncc.ptr<float>(r);
          float* sum_row = sum[k].ptr<float>(r);
          float* count_row = count[k].ptr<float>(r);
          for (int c = 0; c < size.width; ++c) {
            if (seen_runs.WindowInside(r, c, radius)) sum_row[c] += ncc_row[c], count_row[c] += 1.0f;
          }
        }
      }
    }
    for (size_t k = 0; k < num_windows; ++k) {
      cv::Mat mean(size, CV_32F);
      for (int r = 0; r < size.height; ++r) {
        const float* sum_row = sum[k].ptr<float>(r);
        const float* count_row = count[k].ptr<float>(r);
        float* mean_row = mean.ptr<float>(r);
        for (int c = 0; c < size.width; ++c) mean_row[c] = count_row[c] > 0 ? sum_row[c] / count_row[c] : -1.0f;
      }
      ncc_of_plane[k][slot] = mean;
    }
  };
  const auto fold = [&](size_t k, int first, int count, const std::vector<cv::Mat>* choice) {
    cv::parallel_for_(cv::Range(0, size.height), [&](const cv::Range& rows) {
      for (int i = 0; i < count; ++i) {
        const int slot = hold_volumes ? first + i : i;
        folds[k].Add(first + i, ncc_of_plane[k][slot], choice != nullptr ? &(*choice)[slot] : nullptr, rows.start,
                     rows.end);
      }
    });
  };
  for (int first = 0; first < planes; first += batch) {
    const int count = std::min(batch, planes - first);
    cv::parallel_for_(cv::Range(0, count), [&](const cv::Range& range) {
      for (int i = range.start; i < range.end; ++i) sweep_plane(first + i, hold_volumes ? first + i : i);
    });
    if (!hold_volumes) {
      for (size_t k = 0; k < num_windows; ++k) fold(k, first, count, nullptr);
    }
  }

  std::vector<PlaneSweepResult> results;
  for (size_t k = 0; k < num_windows; ++k) {
    if (hold_volumes) {
      std::vector<cv::Mat> choice;
      if (options.semi_global) choice = AggregateNccSemiGlobally(ncc_of_plane[k], ref, options.semi_global_options);
      fold(k, 0, planes, options.semi_global ? &choice : nullptr);
    }
    std::vector<cv::Mat>().swap(ncc_of_plane[k]);  // free each volume once its winners are taken
    results.push_back(folds[k].Finish(ref_var[k], depths, options));
  }
  return results;
}

}  // namespace mvs
