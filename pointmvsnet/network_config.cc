// SPDX-License-Identifier: BSD-3-Clause
#include "pointmvsnet/network_config.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace mvs {
namespace {

std::string JoinDoubles(const std::vector<double>& values) {
  std::ostringstream out;
  out.precision(17);
  for (size_t i = 0; i < values.size(); ++i) out << (i ? "," : "") << values[i];
  return out.str();
}

std::vector<double> SplitDoubles(const std::string& text) {
  std::vector<double> values;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) values.push_back(std::stod(item));
  return values;
}

}  // namespace

void NetworkConfig::Check() const {
  auto fail = [](const std::string& message) { throw std::invalid_argument("NetworkConfig: " + message); };
  if (coordinate_tiling < 1) fail("coordinate_tiling must be >= 1");
  if (num_depth_planes < 8 || num_depth_planes % 8 != 0) fail("num_depth_planes must be a positive multiple of 8");
  if (flow_scales.size() != flow_step_fractions.size())
    fail("flow_scales and flow_step_fractions need the same number of entries");
  double previous = 0.125;
  for (double scale : flow_scales) {
    const double level = std::log2(scale);
    if (!(scale >= 0.125 && scale <= 1.0) || std::abs(level - std::round(level)) > 1e-9)  // NaN too
      fail("each flow scale must be one of 1/8, 1/4, 1/2, 1");
    if (scale < previous) fail("flow scales must not decrease");
    previous = scale;
  }
  for (double step : flow_step_fractions)
    if (!(step > 0) || !std::isfinite(step)) fail("flow step fractions must be positive and finite");
  if (drop_worst_sources < 0) fail("drop_worst_sources must be >= 0");
  if (correlation_groups < 1 || 64 % correlation_groups != 0) fail("correlation_groups must divide 64");
  // Upper bounds far above any useful value, so that the sizes below (and the network's) cannot overflow.
  if (hypotheses_half < 1 || hypotheses_half > 100) fail("hypotheses_half (m) must be in [1, 100]");
  if (knn_window < 3 || knn_window > 101 || knn_window % 2 == 0) fail("knn_window must be odd and in [3, 101]");
  const int min_candidates =
      (knn_window / 2 + 1) * (knn_window / 2 + 1) * std::min(knn_window / 2 + 1, 2 * hypotheses_half + 1);
  if (num_neighbors < 1 || num_neighbors > min_candidates)
    fail("num_neighbors (k) must be in [1, " + std::to_string(min_candidates) +
         "] so that a corner point of the window has enough candidates");
}

std::string DepthSpacingName(DepthSpacing spacing) { return spacing == DepthSpacing::kLinear ? "linear" : "inverse"; }

DepthSpacing DepthSpacingFromName(const std::string& name) {
  if (name == "linear") return DepthSpacing::kLinear;
  if (name == "inverse") return DepthSpacing::kInverse;
  throw std::invalid_argument("depth spacing must be linear or inverse, got '" + name + "'");
}

std::string CoarseCostName(CoarseCost cost) { return cost == CoarseCost::kVariance ? "variance" : "group_correlation"; }

CoarseCost CoarseCostFromName(const std::string& name) {
  if (name == "variance") return CoarseCost::kVariance;
  if (name == "group_correlation") return CoarseCost::kGroupCorrelation;
  throw std::invalid_argument("the coarse cost must be variance or group_correlation, got '" + name + "'");
}

std::string NetworkConfig::ToText() const {
  std::ostringstream out;
  out << "normalization=" << (normalization == Normalization::kBatchNorm ? "batch_norm" : "group_norm") << "\n";
  out << "coordinate_tiling=" << coordinate_tiling << "\n";
  // Written only when not the variance, so that the weights of the paper's cost read and write as before.
  if (coarse_cost != CoarseCost::kVariance) {
    out << "coarse_cost=" << CoarseCostName(coarse_cost) << "\n";
    out << "correlation_groups=" << correlation_groups << "\n";
  }
  out << "num_depth_planes=" << num_depth_planes << "\n";
  out << "depth_spacing=" << DepthSpacingName(depth_spacing) << "\n";
  out << "visibility_aware_variance=" << (visibility_aware_variance ? 1 : 0) << "\n";
  out << "drop_worst_sources=" << drop_worst_sources << "\n";
  out << "flow_scales=" << JoinDoubles(flow_scales) << "\n";
  out << "flow_step_fractions=" << JoinDoubles(flow_step_fractions) << "\n";
  out << "hypotheses_half=" << hypotheses_half << "\n";
  out << "num_neighbors=" << num_neighbors << "\n";
  out << "knn_window=" << knn_window << "\n";
  return out.str();
}

NetworkConfig NetworkConfig::FromText(const std::string& text, const std::string& source_name) {
  NetworkConfig config;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const size_t eq = line.find('=');
    if (eq == std::string::npos) throw std::runtime_error(source_name + ": bad configuration line '" + line + "'");
    const std::string key = line.substr(0, eq), value = line.substr(eq + 1);
    try {
      if (key == "normalization") {
        if (value == "batch_norm")
          config.normalization = Normalization::kBatchNorm;
        else if (value == "group_norm")
          config.normalization = Normalization::kGroupNorm;
        else
          throw std::invalid_argument(value);
      } else if (key == "coordinate_tiling")
        config.coordinate_tiling = std::stoi(value);
      else if (key == "coarse_cost")
        config.coarse_cost = CoarseCostFromName(value);
      else if (key == "correlation_groups")
        config.correlation_groups = std::stoi(value);
      else if (key == "num_depth_planes")
        config.num_depth_planes = std::stoi(value);
      else if (key == "depth_spacing")
        config.depth_spacing = DepthSpacingFromName(value);
      else if (key == "visibility_aware_variance")
        config.visibility_aware_variance = std::stoi(value) != 0;
      else if (key == "drop_worst_sources")
        config.drop_worst_sources = std::stoi(value);
      else if (key == "flow_scales")
        config.flow_scales = SplitDoubles(value);
      else if (key == "flow_step_fractions")
        config.flow_step_fractions = SplitDoubles(value);
      else if (key == "hypotheses_half")
        config.hypotheses_half = std::stoi(value);
      else if (key == "num_neighbors")
        config.num_neighbors = std::stoi(value);
      else if (key == "knn_window")
        config.knn_window = std::stoi(value);
      else
        throw std::runtime_error(source_name + ": unknown configuration key '" + key + "'");
    } catch (const std::logic_error&) {  // std::sto* throw invalid_argument, or out_of_range for huge values
      throw std::runtime_error(source_name + ": bad value '" + value + "' for configuration key '" + key + "'");
    }
  }
  try {
    config.Check();
  } catch (const std::invalid_argument& error) {
    throw std::runtime_error(source_name + ": " + error.what());
  }
  return config;
}

bool NetworkConfig::SameArchitecture(const NetworkConfig& other) const {
  return normalization == other.normalization && coordinate_tiling == other.coordinate_tiling &&
         coarse_cost == other.coarse_cost && CoarseCostChannels() == other.CoarseCostChannels();
}

void NetworkConfig::UseArchitectureOf(const NetworkConfig& other) {
  normalization = other.normalization;
  coordinate_tiling = other.coordinate_tiling;
  coarse_cost = other.coarse_cost;
  correlation_groups = other.correlation_groups;
}

int NetworkConfig::CoarseCostChannels() const { return coarse_cost == CoarseCost::kVariance ? 64 : correlation_groups; }

NetworkConfig TrainingNetworkConfig() {
  NetworkConfig config;
  config.num_depth_planes = 48;
  config.flow_scales = {0.125, 0.25};
  config.flow_step_fractions = {0.75, 0.375};
  return config;
}

void NetworkConfig::UseTestSchedule(int num_iterations) {
  static const std::vector<double> kScales = {0.125, 0.25, 0.5, 1.0}, kSteps = {1.0, 0.75, 0.15, 0.1};
  if (num_iterations < 0 || num_iterations > static_cast<int>(kScales.size())) {
    throw std::invalid_argument("PointFlow iterations must be 0..4, got " + std::to_string(num_iterations));
  }
  flow_scales.assign(kScales.begin(), kScales.begin() + num_iterations);
  flow_step_fractions.assign(kSteps.begin(), kSteps.begin() + num_iterations);
}

}  // namespace mvs
