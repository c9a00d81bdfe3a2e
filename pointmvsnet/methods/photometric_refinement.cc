// SPDX-License-Identifier: BSD-3-Clause
#include "pointmvsnet/methods/photometric_refinement.h"

#include "pointmvsnet/methods/plane_sweep_method.h"

#include <Eigen/Dense>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
#include <sstream>
#include <stdexcept>
#include <string>

namespace mvs {
namespace {

// Where every reference pixel lands in one source: p_src ~ a(c, r) * depth + b, with a = K_s R_rel K_r^-1 [c r 1]
// and b = K_s t_rel, kept per pixel so that each hypothesis costs one multiply-add per pixel.
struct SourceRays {
  cv::Mat a;  // CV_32FC3
  Eigen::Vector3f b;
  cv::Mat gray;
};

SourceRays MakeRays(const PlaneSweepView& reference, const PlaneSweepView& source, const cv::Size& size) {
  const Eigen::Matrix3d R_rel = source.R * reference.R.transpose();
  const Eigen::Vector3d t_rel = source.t - R_rel * reference.t;
  const Eigen::Matrix3d A = source.K * R_rel * reference.K.inverse();
  SourceRays rays;
  rays.a.create(size, CV_32FC3);
  for (int r = 0; r < size.height; ++r) {
    cv::Vec3f* row = rays.a.ptr<cv::Vec3f>(r);
    for (int c = 0; c < size.width; ++c) {
      const Eigen::Vector3d v = A * Eigen::Vector3d(c, r, 1);
      row[c] = cv::Vec3f(static_cast<float>(v.x()), static_cast<float>(v.y()), static_cast<float>(v.z()));
    }
  }
  rays.b = (source.K * t_rel).cast<float>();
  rays.gray = GrayFloatImage(source.image);
  return rays;
}

// The source resampled at the reference pixels' projections of `depth`, and where that sample exists (inside the
// source, in front of it, and a depth to project).
void WarpSource(const SourceRays& rays, const cv::Mat& depth, cv::Mat* warped, cv::Mat* seen) {
  const cv::Size size = depth.size();
  cv::Mat map_x(size, CV_32F), map_y(size, CV_32F);
  *seen = cv::Mat::zeros(size, CV_32F);
  const float max_x = static_cast<float>(rays.gray.cols - 1), max_y = static_cast<float>(rays.gray.rows - 1);
  cv::parallel_for_(cv::Range(0, size.height), [&](const cv::Range& rows) {
    for (int r = rows.start; r < rows.end; ++r) {
      const cv::Vec3f* a = rays.a.ptr<cv::Vec3f>(r);
      const float* d = depth.ptr<float>(r);
      float* x = map_x.ptr<float>(r);
      float* y = map_y.ptr<float>(r);
      float* s = seen->ptr<float>(r);
      for (int c = 0; c < size.width; ++c) {
        const float z = a[c][2] * d[c] + rays.b.z();
        x[c] = y[c] = -1;
        if (!(d[c] > 0) || !(z > 1e-6f)) continue;
        const float u = (a[c][0] * d[c] + rays.b.x()) / z, v = (a[c][1] * d[c] + rays.b.y()) / z;
        if (u < 0 || v < 0 || u > max_x || v > max_y) continue;
        x[c] = u, y[c] = v, s[c] = 1;
      }
    }
  });
  cv::remap(rays.gray, *warped, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_CONSTANT, 0);
}

// The surface a round's windows follow and its hypotheses are relative to: the round's input itself, or (in a
// buffer of its own, never the input's) its median or its blur normalised over the pixels with a depth.
cv::Mat SearchShape(const cv::Mat& base, int round, const PhotometricRefinementOptions& options) {
  cv::Mat shape;
  if (round > 0 && options.shape_median_size > 0) {
    cv::medianBlur(base, shape, options.shape_median_size);
    base.copyTo(shape, shape <= 0);
  } else if (round == 0 && options.first_shape_sigma > 0) {
    cv::Mat valid, blurred, weight;
    cv::Mat(base > 0).convertTo(valid, CV_32F, 1.0 / 255);
    cv::GaussianBlur(base, blurred, cv::Size(), options.first_shape_sigma);
    cv::GaussianBlur(valid, weight, cv::Size(), options.first_shape_sigma);
    cv::divide(blurred, cv::max(weight, 1e-6), shape);
    shape.setTo(0.0f, base <= 0);
  } else {
    shape = base;
  }
  return shape;
}

}  // namespace

void PhotometricRefinementOptions::Check(const std::string& prefix) const {
  auto require = [&prefix](bool ok, const std::string& what) {
    if (!ok) throw std::invalid_argument(prefix + what);
  };
  require(rounds >= 0, "rounds must be >= 0");
  require(search_range > 0 && search_range < 0.5, "search_range must be in (0, 0.5)");
  require(steps_per_side >= 1, "steps_per_side must be >= 1");
  require(refine_steps_per_side >= 1, "refine_steps_per_side must be >= 1");
  require(window_radius >= 1, "window_radius must be >= 1");
  require(min_ncc >= -1 && min_ncc <= 1, "min_ncc must be in [-1, 1]");
  require(min_peak_margin >= 0, "min_peak_margin must be >= 0");
  require(min_gain >= 0, "min_gain must be >= 0");
  require(gain_free_range >= 0, "gain_free_range must be >= 0");
  require(min_texture_sigma >= 0, "min_texture_sigma must be >= 0");
  require(num_best_sources >= 0, "num_best_sources must be >= 0");
  require(drop_unconfirmed >= 0 && drop_unconfirmed <= 2, "drop_unconfirmed must be 0, 1 or 2");
  require(first_shape_sigma >= 0, "first_shape_sigma must be >= 0");
  require(shape_median_size == 0 || shape_median_size == 3 || shape_median_size == 5,
          "shape_median_size must be 0, 3 or 5");
}

PhotometricRefinementOptions PhotometricRefinementOptions::WithOverrides(const std::string& overrides) const {
  PhotometricRefinementOptions result = *this;
  std::stringstream items(overrides);
  std::string item;
  while (std::getline(items, item, ',')) {
    if (item.empty()) continue;
    const size_t equals = item.find('=');
    const std::string name = item.substr(0, equals);
    const std::string text = equals == std::string::npos ? "" : item.substr(equals + 1);
    double value = 0;
    try {
      size_t used = 0;
      value = std::stod(text, &used);
      if (used != text.size()) throw std::invalid_argument("trailing");
    } catch (const std::exception&) {
      throw std::invalid_argument("photometric refinement: '" + item + "' is not name=number");
    }
    if (name == "rounds")
      result.rounds = static_cast<int>(value);
    else if (name == "search_range")
      result.search_range = value;
    else if (name == "steps_per_side")
      result.steps_per_side = static_cast<int>(value);
    else if (name == "refine_steps_per_side")
      result.refine_steps_per_side = static_cast<int>(value);
    else if (name == "window_radius")
      result.window_radius = static_cast<int>(value);
    else if (name == "min_ncc")
      result.min_ncc = value;
    else if (name == "min_peak_margin")
      result.min_peak_margin = value;
    else if (name == "min_gain")
      result.min_gain = value;
    else if (name == "gain_free_range")
      result.gain_free_range = value;
    else if (name == "min_texture_sigma")
      result.min_texture_sigma = value;
    else if (name == "num_best_sources")
      result.num_best_sources = static_cast<int>(value);
    else if (name == "drop_unconfirmed")
      result.drop_unconfirmed = static_cast<int>(value);
    else if (name == "first_shape_sigma")
      result.first_shape_sigma = value;
    else if (name == "shape_median_size")
      result.shape_median_size = static_cast<int>(value);
    else
      throw std::invalid_argument("photometric refinement: unknown option '" + name + "'");
  }
  return result;
}

PhotometricRefinementResult RefineDepthPhotometrically(const PlaneSweepView& reference,
                                                       const std::vector<PlaneSweepView>& sources, const cv::Mat& depth,
                                                       const PhotometricRefinementOptions& options) {
  options.Check();
  if (sources.empty()) throw std::invalid_argument("RefineDepthPhotometrically: need at least one source view");
  if (depth.type() != CV_32F || depth.size() != reference.image.size()) {
    throw std::invalid_argument("RefineDepthPhotometrically: the depth map must be CV_32F of the reference's size");
  }
  const cv::Size size = depth.size();
  const int radius = options.window_radius;
  const cv::Mat ref = GrayFloatImage(reference.image);
  const cv::Mat ref_mean = WindowMean(ref, radius);
  const cv::Mat ref_var = WindowVariance(ref, ref_mean, radius);
  std::vector<SourceRays> rays;
  for (const PlaneSweepView& source : sources) rays.push_back(MakeRays(reference, source, size));

  const int later_steps = options.refine_steps_per_side * (options.shape_median_size > 0 ? 2 : 1);
  const int max_hypotheses = 2 * std::max(options.steps_per_side, later_steps) + 1;
  const int num_sources = static_cast<int>(sources.size());
  const int best_count = options.num_best_sources > 0 ? std::min(options.num_best_sources, num_sources) : num_sources;
  const float min_variance = static_cast<float>(options.min_texture_sigma * options.min_texture_sigma);

  PhotometricRefinementResult result;
  result.depth = depth.clone();
  result.best_ncc = cv::Mat(size, CV_32F, cv::Scalar(-1.0f));
  cv::Mat moved = cv::Mat::zeros(size, CV_8U);
  cv::Mat confirmed = cv::Mat::zeros(size, CV_8U);  // some round accepted an NCC peak
  double step = options.search_range / options.steps_per_side;
  std::vector<cv::Mat> score(max_hypotheses);  // mean NCC of the best sources per hypothesis
  for (int round = 0; round < options.rounds; ++round) {
    const bool follow_median = round > 0 && options.shape_median_size > 0;
    int n = round == 0 ? options.steps_per_side : options.refine_steps_per_side;
    if (round > 0) step /= n;  // the last round's step, in n steps per side
    if (follow_median) n *= 2;
    const int hypotheses = 2 * n + 1;
    const cv::Mat base = result.depth.clone();
    const cv::Mat shape = SearchShape(base, round, options);  // pixels without a peak keep `base`
    // Hypotheses are independent: each is one task on OpenCV's threads (the OpenCV calls inside run serially).
    const auto score_hypothesis = [&](int k) {
      const cv::Mat hypothesis = shape * (1.0 + k * step);
      std::vector<cv::Mat> source_ncc(num_sources);  // per source, -2 where it does not see the whole window
      for (int s = 0; s < num_sources; ++s) {
        cv::Mat warped, seen;
        WarpSource(rays[s], hypothesis, &warped, &seen);
        source_ncc[s] = WindowNccWhereSeen(ref, ref_mean, ref_var, warped, seen, radius, -2.0f);
      }
      cv::Mat& mean = score[k + n];
      mean.create(size, CV_32F);
      std::vector<float> values(num_sources);
      for (int r = 0; r < size.height; ++r) {
        float* out = mean.ptr<float>(r);
        for (int c = 0; c < size.width; ++c) {
          int seen_by = 0;
          for (int s = 0; s < num_sources; ++s) {
            const float v = source_ncc[s].ptr<float>(r)[c];
            if (v > -1.5f) values[seen_by++] = v;
          }
          if (seen_by == 0) {
            out[c] = -1;
            continue;
          }
          const int used = std::min(best_count, seen_by);
          if (used < seen_by)
            std::partial_sort(values.begin(), values.begin() + used, values.begin() + seen_by, std::greater<float>());
          float sum = 0;
          for (int i = 0; i < used; ++i) sum += values[i];
          out[c] = sum / used;
        }
      }
    };
    cv::parallel_for_(cv::Range(-n, n + 1), [&](const cv::Range& range) {
      for (int k = range.start; k < range.end; ++k) score_hypothesis(k);
    });
    cv::parallel_for_(cv::Range(0, size.height), [&](const cv::Range& rows) {
      for (int r = rows.start; r < rows.end; ++r) {
        const float* d0 = base.ptr<float>(r);
        const float* center = shape.ptr<float>(r);
        const float* variance = ref_var.ptr<float>(r);
        float* d = result.depth.ptr<float>(r);
        float* best_ncc = result.best_ncc.ptr<float>(r);
        for (int c = 0; c < size.width; ++c) {
          if (!(d0[c] > 0)) continue;
          int best = 0;
          float best_value = -2;
          double curve_sum = 0;
          for (int h = 0; h < hypotheses; ++h) {
            const float v = score[h].ptr<float>(r)[c];
            curve_sum += v;
            if (v > best_value) best_value = v, best = h;
          }
          best_ncc[c] = best_value;
          // A winner on the searched range's edge is no peak: the match may lie further, or nowhere.
          if (best == 0 || best == hypotheses - 1 || best_value < options.min_ncc || variance[c] < min_variance ||
              best_value - curve_sum / hypotheses < options.min_peak_margin ||
              (round == 0 && std::abs(best - n) * step > options.gain_free_range &&
               best_value - score[n].ptr<float>(r)[c] < options.min_gain))
            continue;
          confirmed.ptr<uchar>(r)[c] = 1;
          const double a = score[best - 1].ptr<float>(r)[c], b = best_value, e = score[best + 1].ptr<float>(r)[c];
          const double curvature = a - 2 * b + e;
          const double offset = curvature < 0 ? std::clamp(0.5 * (a - e) / curvature, -0.5, 0.5) : 0.0;
          const double k = best - n + offset;
          const float refined = static_cast<float>(center[c] * (1.0 + k * step));
          if (refined != d0[c]) {
            d[c] = refined;
            moved.ptr<uchar>(r)[c] = 1;
          }
        }
      }
    });
  }
  const int with_depth = cv::countNonZero(depth > 0);
  result.changed_fraction = with_depth > 0 ? static_cast<double>(cv::countNonZero(moved)) / with_depth : 0.0;
  if (options.Enabled() && options.drop_unconfirmed > 0) {  // rounds 0 is off: nothing was searched
    cv::Mat drop = (confirmed == 0) & (depth > 0);
    if (options.drop_unconfirmed == 1) drop &= ref_var >= min_variance;
    result.depth.setTo(0.0f, drop);
    result.dropped_fraction = with_depth > 0 ? static_cast<double>(cv::countNonZero(drop)) / with_depth : 0.0;
  }
  return result;
}

PhotometricRefinementResult RefineDepthMapPhotometrically(const InputView& reference,
                                                          const std::vector<InputView>& sources, const cv::Mat& depth,
                                                          const PhotometricRefinementOptions& options) {
  return RefineDepthPhotometrically(ToPlaneSweepView(reference, depth.size()),
                                    ToPlaneSweepSources(reference, sources, depth.size()), depth, options);
}

}  // namespace mvs
