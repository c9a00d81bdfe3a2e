// SPDX-License-Identifier: BSD-3-Clause
// Small order statistics shared by the scores (depth maps, clouds, registration residuals).
#pragma once

#include <algorithm>
#include <vector>

namespace mvs {

// The median (the mean of the two middle values for an even count); 0 for no values.
template <typename T>
double Median(std::vector<T> values) {
  if (values.empty()) return 0.0;
  const size_t mid = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + mid, values.end());
  const double upper = values[mid];
  if (values.size() % 2 == 1) return upper;
  return 0.5 * (upper + *std::max_element(values.begin(), values.begin() + mid));
}

}  // namespace mvs
