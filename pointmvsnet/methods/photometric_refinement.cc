// SPDX-License-Identifier: BSD-3-Clause
#include "pointmvsnet/methods/photometric_refinement.h"

#include "pointmvsnet/methods/plane_sweep_method.h"

#include <Eigen/Dense>
#include <opencv2/core/hal/intrin.hpp>
#include <opencv2/core/utility.hpp>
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

SourceRays MakeRays(const InputView& reference, const InputView& source, const cv::Size& size) {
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

// Where reference pixel c of a row lands in the source at depth d (as MakeRays' rays): (x, y), or (-1, -1) where no
// sample exists (no depth, behind the source, outside it).
inline void ProjectPixel(const float* a, float d, const Eigen::Vector3f& b, float max_x, float max_y, float* x,
                         float* y) {
  const float z = a[2] * d + b.z();
  *x = *y = -1;
  if (!(d > 0) || !(z > 1e-6f)) return;
  const float u = (a[0] * d + b.x()) / z, v = (a[1] * d + b.y()) / z;
  if (u < 0 || v < 0 || u > max_x || v > max_y) return;
  *x = u, *y = v;
}

// The source resampled at the reference pixels' projections of `depth` (0 where no sample exists); `map_x` is -1
// exactly there. Four pixels at a time with OpenCV's universal intrinsics: the same float operations as
// ProjectPixel, so the same maps bit for bit. The maps are the caller's buffers, reused from one source to the next.
void WarpSource(const SourceRays& rays, const cv::Mat& depth, cv::Mat* map_x, cv::Mat* map_y, cv::Mat* warped) {
  const cv::Size size = depth.size();
  map_x->create(size, CV_32F);
  map_y->create(size, CV_32F);
  const float max_x = static_cast<float>(rays.gray.cols - 1), max_y = static_cast<float>(rays.gray.rows - 1);
  for (int r = 0; r < size.height; ++r) {
    const float* a = rays.a.ptr<float>(r);
    const float* d = depth.ptr<float>(r);
    float* x = map_x->ptr<float>(r);
    float* y = map_y->ptr<float>(r);
    int c = 0;
#if CV_SIMD128
    const cv::v_float32x4 bx = cv::v_setall_f32(rays.b.x()), by = cv::v_setall_f32(rays.b.y()),
                          bz = cv::v_setall_f32(rays.b.z()), zero = cv::v_setzero_f32(),
                          min_z = cv::v_setall_f32(1e-6f), none = cv::v_setall_f32(-1.0f),
                          last_x = cv::v_setall_f32(max_x), last_y = cv::v_setall_f32(max_y);
    for (; c + 4 <= size.width; c += 4) {
      cv::v_float32x4 a0, a1, a2;
      cv::v_load_deinterleave(a + 3 * c, a0, a1, a2);
      const cv::v_float32x4 dc = cv::v_load(d + c);
      const cv::v_float32x4 z = a2 * dc + bz;
      const cv::v_float32x4 u = (a0 * dc + bx) / z, v = (a1 * dc + by) / z;
      const cv::v_float32x4 seen = (dc > zero) & (z > min_z) & ~((u < zero) | (v < zero) | (u > last_x) | (v > last_y));
      cv::v_store(x + c, cv::v_select(seen, u, none));
      cv::v_store(y + c, cv::v_select(seen, v, none));
    }
#endif
    for (; c < size.width; ++c) ProjectPixel(a + 3 * c, d[c], rays.b, max_x, max_y, x + c, y + c);
  }
  cv::remap(rays.gray, *warped, *map_x, *map_y, cv::INTER_LINEAR, cv::BORDER_CONSTANT, 0);
}

// One task's buffers, reused from one hypothesis and source to the next: fresh image-sized allocations are page
// faults, which cost more than the arithmetic.
struct WindowNccScratch {
  cv::Mat hypothesis, map_x, map_y, warped, packed, means, sum, seen_by;
  std::vector<float> ncc;
};

// The window means of one source's four per-pixel NCC terms at one hypothesis: the warped value, its square, its
// product with the reference and whether it was seen, packed in one 4-channel image and box-filtered at once.
void WarpedWindowMeans(const SourceRays& rays, const cv::Mat& depth, const cv::Mat& ref, int radius,
                       WindowNccScratch* scratch) {
  WarpSource(rays, depth, &scratch->map_x, &scratch->map_y, &scratch->warped);
  const cv::Size size = depth.size();
  scratch->packed.create(size, CV_32FC4);
  for (int r = 0; r < size.height; ++r) {
    const float* w = scratch->warped.ptr<float>(r);
    const float* x = scratch->map_x.ptr<float>(r);
    const float* g = ref.ptr<float>(r);
    cv::Vec4f* out = scratch->packed.ptr<cv::Vec4f>(r);
    for (int c = 0; c < size.width; ++c) out[c] = {w[c], w[c] * w[c], g[c] * w[c], x[c] != -1.0f ? 1.0f : 0.0f};
  }
  cv::boxFilter(scratch->packed, scratch->means, CV_32F, cv::Size(2 * radius + 1, 2 * radius + 1), cv::Point(-1, -1),
                true, cv::BORDER_REFLECT);
}

// The NCC at one pixel from its window means, or -2 where the window was not wholly seen: WindowNccWhereSeen's
// float operations in its order, so the same value bit for bit.
inline float NccOfMeans(const float* means, float ref_mean, float ref_var) {
  if (!(means[3] > 0.999f)) return -2.0f;
  const float warped_mean = means[0];
  const float warped_var = std::max(means[1] - warped_mean * warped_mean, 0.0f);
  const float covariance = means[2] - ref_mean * warped_mean;
  return covariance / std::sqrt(ref_var * warped_var + 1e-3f);
}

// Row r of one source's NCC (NccOfMeans) into `ncc`.
void NccRow(const cv::Mat& means, const cv::Mat& ref_mean, const cv::Mat& ref_var, int r, float* ncc) {
  const float* m = means.ptr<float>(r);
  const float* rm = ref_mean.ptr<float>(r);
  const float* rv = ref_var.ptr<float>(r);
  const int width = means.cols;
  int c = 0;
#if CV_SIMD128
  const cv::v_float32x4 zero = cv::v_setzero_f32(), all_seen = cv::v_setall_f32(0.999f),
                        epsilon = cv::v_setall_f32(1e-3f), outside = cv::v_setall_f32(-2.0f);
  for (; c + 4 <= width; c += 4) {
    cv::v_float32x4 warped_mean, warped_square, product, seen;
    cv::v_load_deinterleave(m + 4 * c, warped_mean, warped_square, product, seen);
    const cv::v_float32x4 warped_var = cv::v_max(warped_square - warped_mean * warped_mean, zero);
    const cv::v_float32x4 covariance = product - cv::v_load(rm + c) * warped_mean;
    const cv::v_float32x4 value = covariance / cv::v_sqrt(cv::v_load(rv + c) * warped_var + epsilon);
    cv::v_store(ncc + c, cv::v_select(seen > all_seen, value, outside));
  }
#endif
  for (; c < width; ++c) ncc[c] = NccOfMeans(m + 4 * c, rm[c], rv[c]);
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

PhotometricRefinementResult RefineDepthPhotometrically(const InputView& reference,
                                                       const std::vector<InputView>& sources, const cv::Mat& depth,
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
  for (const InputView& source : sources) rays.push_back(MakeRays(reference, source, size));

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
    // Hypotheses are independent: they are split in stripes, one a thread on OpenCV's threads (the OpenCV calls
    // inside run serially).
    const auto score_hypothesis = [&](int k, WindowNccScratch& scratch) {
      shape.convertTo(scratch.hypothesis, CV_32F, 1.0 + k * step);  // as shape * (1 + k step)
      const cv::Mat& hypothesis = scratch.hypothesis;
      cv::Mat& mean = score[k + n];
      mean.create(size, CV_32F);
      if (best_count >= num_sources) {
        // The mean over every source that sees the window (NCC > -1.5, as below), summed in source order as the
        // partial-sort path below sums it when it sorts nothing.
        scratch.sum.create(size, CV_32F);
        scratch.sum.setTo(0.0f);
        scratch.seen_by.create(size, CV_32S);
        scratch.seen_by.setTo(0);
        scratch.ncc.resize(size.width);
        float* ncc = scratch.ncc.data();
        for (int s = 0; s < num_sources; ++s) {
          WarpedWindowMeans(rays[s], hypothesis, ref, radius, &scratch);
          for (int r = 0; r < size.height; ++r) {
            NccRow(scratch.means, ref_mean, ref_var, r, ncc);
            float* sum_row = scratch.sum.ptr<float>(r);
            int* seen_row = scratch.seen_by.ptr<int>(r);
            for (int c = 0; c < size.width; ++c)
              if (ncc[c] > -1.5f) sum_row[c] += ncc[c], ++seen_row[c];
          }
        }
        for (int r = 0; r < size.height; ++r) {
          const float* sum_row = scratch.sum.ptr<float>(r);
          const int* seen_row = scratch.seen_by.ptr<int>(r);
          float* out = mean.ptr<float>(r);
          for (int c = 0; c < size.width; ++c) out[c] = seen_row[c] == 0 ? -1.0f : sum_row[c] / seen_row[c];
        }
        return;
      }
      std::vector<cv::Mat> source_ncc(num_sources);  // per source, -2 where it does not see the whole window
      for (int s = 0; s < num_sources; ++s) {
        WarpedWindowMeans(rays[s], hypothesis, ref, radius, &scratch);
        source_ncc[s].create(size, CV_32F);
        for (int r = 0; r < size.height; ++r) NccRow(scratch.means, ref_mean, ref_var, r, source_ncc[s].ptr<float>(r));
      }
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
    // Each stripe with its buffers (hypotheses cost alike, so one stripe a thread balances).
    cv::parallel_for_(
        cv::Range(-n, n + 1),
        [&](const cv::Range& range) {
          WindowNccScratch scratch;
          for (int k = range.start; k < range.end; ++k) score_hypothesis(k, scratch);
        },
        std::max(1, cv::getNumThreads()));
    cv::parallel_for_(cv::Range(0, size.height), [&](const cv::Range& rows) {
      // Each pixel's winner (the first best) and the curve's sum, the hypotheses in order; a row at a time, each
      // hypothesis' row read in one stream.
      std::vector<int> row_best(size.width);
      std::vector<float> row_best_value(size.width);
      std::vector<double> row_curve_sum(size.width);
      for (int r = rows.start; r < rows.end; ++r) {
        const float* d0 = base.ptr<float>(r);
        const float* center = shape.ptr<float>(r);
        const float* variance = ref_var.ptr<float>(r);
        float* d = result.depth.ptr<float>(r);
        float* best_ncc = result.best_ncc.ptr<float>(r);
        std::fill(row_best.begin(), row_best.end(), 0);
        std::fill(row_best_value.begin(), row_best_value.end(), -2.0f);
        std::fill(row_curve_sum.begin(), row_curve_sum.end(), 0.0);
        for (int h = 0; h < hypotheses; ++h) {
          const float* values = score[h].ptr<float>(r);
          for (int c = 0; c < size.width; ++c) {
            row_curve_sum[c] += values[c];
            if (values[c] > row_best_value[c]) row_best_value[c] = values[c], row_best[c] = h;
          }
        }
        for (int c = 0; c < size.width; ++c) {
          if (!(d0[c] > 0)) continue;
          const int best = row_best[c];
          const float best_value = row_best_value[c];
          const double curve_sum = row_curve_sum[c];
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
  return RefineDepthPhotometrically(ViewAtSize(reference, depth.size()),
                                    SourcesAtReferenceScale(reference, sources, depth.size()), depth, options);
}

}  // namespace mvs
