// SPDX-License-Identifier: BSD-3-Clause
#include "fusion_bridge/photometric_filter.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace mvs {

void PhotometricFilterOptions::Check() const {
  if (min_confidence.empty()) throw std::runtime_error("photometric filter: min_confidence needs a value");
  for (const double value : min_confidence) {
    // Confidences are probabilities: a threshold above 1 would remove every depth.
    if (!std::isfinite(value) || value < 0.0 || value > 1.0) {
      throw std::runtime_error(
          "photometric filter: min_confidence values must be in [0, 1] (confidences are "
          "probabilities), got " +
          std::to_string(value));
    }
  }
}

bool PhotometricFilterOptions::Enabled() const {
  return std::any_of(min_confidence.begin(), min_confidence.end(), [](double v) { return v > 0.0; });
}

std::vector<double> ParseConfidenceThresholds(const std::string& text) {
  std::vector<double> values;
  std::stringstream stream(text);
  std::string item;
  while (std::getline(stream, item, ',')) {
    size_t used = 0;
    double value = 0.0;
    try {
      value = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || item.find_first_not_of(" \t", used) != std::string::npos) {
      throw std::runtime_error("photometric filter: cannot parse confidence threshold '" + item + "' in '" + text +
                               "' (expected e.g. 0.2 or 0.2,0.1)");
    }
    values.push_back(value);
  }
  if (values.empty()) throw std::runtime_error("photometric filter: empty confidence threshold list");
  return values;
}

size_t ApplyPhotometricFilter(const MatFile& confidence, const PhotometricFilterOptions& options, MatFile* depth,
                              const std::string& confidence_name) {
  options.Check();
  if (confidence.empty()) throw std::runtime_error(confidence_name + ": empty confidence map");
  const size_t channels = static_cast<size_t>(confidence.channels());
  if (options.min_confidence.size() != 1 && options.min_confidence.size() < channels) {
    throw std::runtime_error(confidence_name + ": has " + std::to_string(channels) + " channel(s) but " +
                             std::to_string(options.min_confidence.size()) + " confidence thresholds were given");
  }
  const auto threshold = [&](size_t k) {
    return options.min_confidence.size() == 1 ? options.min_confidence[0] : options.min_confidence[k];
  };
  const int width = depth->width();
  const int height = depth->height();
  size_t removed = 0;
  for (int r = 0; r < height; ++r) {
    // Same image point: row r of an h-row map is image row r * H / h, i.e. confidence row r * hc / h.
    const int cr = std::min(confidence.height() - 1,
                            static_cast<int>(std::lround(static_cast<double>(r) * confidence.height() / height)));
    for (int c = 0; c < width; ++c) {
      if (!(depth->at(r, c) > 0.0f)) continue;
      const int cc = std::min(confidence.width() - 1,
                              static_cast<int>(std::lround(static_cast<double>(c) * confidence.width() / width)));
      for (size_t k = 0; k < channels; ++k) {
        if (confidence.at(cr, cc, static_cast<int>(k)) < threshold(k)) {
          depth->at(r, c) = 0.0f;
          ++removed;
          break;
        }
      }
    }
  }
  return removed;
}

}  // namespace mvs
