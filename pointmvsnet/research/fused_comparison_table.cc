// SPDX-License-Identifier: BSD-3-Clause
#include "pointmvsnet/research/fused_comparison_table.h"

#include <cstdio>
#include <map>
#include <sstream>
#include <utility>

namespace mvs {
namespace {

std::string Format(const char* format, double value) {
  char text[64];
  std::snprintf(text, sizeof(text), format, value);
  return text;
}

std::string Percent(double value) { return Format("%.1f %%", value); }

std::string Metres(double threshold) { return Format("%g", threshold) + " m"; }

// The pooled and mean figures of one method's successful scenes.
struct MethodPool {
  int scenes = 0;
  int ok = 0;
  int64_t points = 0;
  int64_t gt_points = 0;
  int views = 0;
  double seconds = 0;
  double seconds_per_view_sum = 0;
  std::vector<double> precision_by_points, recall_by_gt, precision_sum, recall_sum, f_sum;
  std::vector<int> precision_count;

  MethodPool(const std::vector<FusedRow>& rows, const std::string& method, size_t num_thresholds)
      : precision_by_points(num_thresholds),
        recall_by_gt(num_thresholds),
        precision_sum(num_thresholds),
        recall_sum(num_thresholds),
        f_sum(num_thresholds),
        precision_count(num_thresholds) {
    for (const FusedRow& row : rows) {
      if (row.method != method) continue;
      ++scenes;
      if (!row.Ok()) continue;
      ++ok;
      points += row.points;
      gt_points += row.gt_points;
      views += row.views;
      seconds += row.seconds;
      seconds_per_view_sum += row.views > 0 ? row.seconds / row.views : 0;
      for (size_t k = 0; k < num_thresholds && k < row.scores.size(); ++k) {
        const FusedScore& score = row.scores[k];
        if (score.has_precision) {
          precision_by_points[k] += score.precision * row.points;
          precision_sum[k] += score.precision;
          ++precision_count[k];
        }
        recall_by_gt[k] += score.recall * row.gt_points;
        recall_sum[k] += score.recall;
        f_sum[k] += score.f;
      }
    }
  }
  double PooledPrecision(size_t k) const { return points > 0 ? precision_by_points[k] / points : 0; }
  double PooledRecall(size_t k) const { return gt_points > 0 ? recall_by_gt[k] / gt_points : 0; }
  double PooledF(size_t k) const { return FScore(PooledPrecision(k), PooledRecall(k)); }
  double SecondsPerView() const { return views > 0 ? seconds / views : 0; }
};

std::string EmptyCells(size_t count) {
  std::string cells;
  for (size_t i = 0; i < count; ++i) cells += " |";
  return cells;
}

}  // namespace

double FScore(double precision, double recall) {
  return precision + recall > 0 ? 2 * precision * recall / (precision + recall) : 0;
}

std::string FusedTable(const std::vector<FusedRow>& rows, const std::vector<std::string>& methods,
                       const std::vector<double>& thresholds) {
  std::ostringstream out;
  out << "| method | scene | views | fused points";
  std::string rule = "|---|---|---:|---:";
  for (const double t : thresholds) {
    out << " | P @ " << Metres(t) << " | R @ " << Metres(t) << " | F @ " << Metres(t);
    rule += "|---:|---:|---:";
  }
  out << " | stereo s / view |\n" << rule << "|---:|\n";
  const size_t nt = thresholds.size();
  for (const std::string& method : methods) {
    for (const FusedRow& row : rows) {
      if (row.method != method) continue;
      out << "| " << row.method << " | " << row.scene_index << " " << row.scene_name << " | " << row.views;
      if (!row.Ok()) {
        out << " | " << row.status << " |" << EmptyCells(3 * nt + 1) << "\n";
        continue;
      }
      out << " | " << row.points;
      for (size_t k = 0; k < nt; ++k) {
        const FusedScore score = k < row.scores.size() ? row.scores[k] : FusedScore{};
        out << " | " << (score.has_precision ? Percent(score.precision) : "-") << " | " << Percent(score.recall)
            << " | " << Percent(score.f);
      }
      out << " | " << Format("%.2f", row.views > 0 ? row.seconds / row.views : 0) << " |\n";
    }
    const MethodPool pool(rows, method, nt);
    if (pool.ok == 0) {
      out << "| " << method << " | pooled (0 of " << pool.scenes << " scenes) | | no scene succeeded |"
          << EmptyCells(3 * nt + 1) << "\n";
      continue;
    }
    out << "| " << method << " | **pooled** (" << pool.ok << " of " << pool.scenes << " scenes) | " << pool.views
        << " | " << pool.points;
    for (size_t k = 0; k < nt; ++k) {
      out << " | " << Percent(pool.PooledPrecision(k)) << " | " << Percent(pool.PooledRecall(k)) << " | "
          << Percent(pool.PooledF(k));
    }
    out << " | " << Format("%.2f", pool.SecondsPerView()) << " |\n";
    out << "| " << method << " | **mean** (" << pool.ok << " of " << pool.scenes << " scenes) | "
        << Format("%.1f", static_cast<double>(pool.views) / pool.ok) << " | "
        << Format("%.0f", static_cast<double>(pool.points) / pool.ok);
    for (size_t k = 0; k < nt; ++k) {
      out << " | " << (pool.precision_count[k] > 0 ? Percent(pool.precision_sum[k] / pool.precision_count[k]) : "-")
          << " | " << Percent(pool.recall_sum[k] / pool.ok) << " | " << Percent(pool.f_sum[k] / pool.ok);
    }
    out << " | " << Format("%.2f", pool.seconds_per_view_sum / pool.ok) << " |\n";
  }
  return out.str();
}

namespace {

// Pixel rows pooled by (method, map), in order of first appearance.
struct PixelPool {
  std::string method, map;
  int scenes = 0;
  int64_t gt = 0, predicted = 0, within[3] = {0, 0, 0};
};

std::vector<PixelPool> PoolPixels(const std::vector<PixelRow>& rows) {
  std::vector<PixelPool> pools;
  std::map<std::pair<std::string, std::string>, size_t> index;
  for (const PixelRow& row : rows) {
    const auto key = std::make_pair(row.method, row.map);
    auto it = index.find(key);
    if (it == index.end()) {
      it = index.emplace(key, pools.size()).first;
      pools.push_back(PixelPool{row.method, row.map});
    }
    PixelPool& pool = pools[it->second];
    ++pool.scenes;
    pool.gt += row.gt_pixels;
    pool.predicted += row.predicted_pixels;
    for (int k = 0; k < 3; ++k) pool.within[k] += row.within[k];
  }
  return pools;
}

double Share(int64_t part, int64_t whole) { return whole > 0 ? static_cast<double>(part) / whole : 0; }

}  // namespace

std::string PixelTable(const std::vector<PixelRow>& rows) {
  std::ostringstream out;
  out << "| method | map | completeness | within 1 % | within 2 % | within 5 % | ground truth within 2 % |\n"
         "|---|---|---:|---:|---:|---:|---:|\n";
  for (const PixelPool& pool : PoolPixels(rows)) {
    out << "| " << pool.method << " | " << pool.map << " (" << pool.scenes << " scenes) | "
        << Format("%.3f", Share(pool.predicted, pool.gt));
    for (int k = 0; k < 3; ++k) out << " | " << Format("%.3f", Share(pool.within[k], pool.predicted));
    out << " | " << Format("%.3f", Share(pool.within[1], pool.gt)) << " |\n";
  }
  return out.str();
}

std::string SummaryTable(const std::vector<FusedRow>& rows, const std::vector<PixelRow>& pixels,
                         const std::vector<std::string>& methods, const std::vector<double>& thresholds,
                         const std::vector<std::string>& own_maps, const std::string& fused_map) {
  std::ostringstream out;
  out << "| pooled over the scenes | scenes";
  std::string rule = "|---|---:";
  for (const double t : thresholds) {
    out << " | F @ " << Format("%g", t * 100) << " cm";
    rule += "|---:";
  }
  out << " | ground-truth pixels within 2 %: own map | filtered map | stereo s / view |\n"
      << rule << "|---:|---:|---:|\n";
  const std::vector<PixelPool> pixel_pools = PoolPixels(pixels);
  for (const std::string& method : methods) {
    const MethodPool pool(rows, method, thresholds.size());
    out << "| " << method << " | " << pool.ok << " of " << pool.scenes;
    for (size_t k = 0; k < thresholds.size(); ++k) out << " | " << (pool.ok > 0 ? Percent(pool.PooledF(k)) : "-");
    const auto within = [&](const std::string& map) -> std::string {
      for (const PixelPool& pixel : pixel_pools) {
        if (pixel.method == method && pixel.map == map) return Format("%.3f", Share(pixel.within[1], pixel.gt));
      }
      return "";
    };
    std::string own;
    for (const std::string& map : own_maps) {
      if (own.empty()) own = within(map);
    }
    const std::string filtered = within(fused_map);
    out << " | " << (own.empty() ? "-" : own) << " | " << (filtered.empty() ? "-" : filtered) << " | "
        << (pool.ok > 0 && pool.seconds > 0 ? Format("%.2f", pool.SecondsPerView()) : "") << " |\n";
  }
  return out.str();
}

}  // namespace mvs
