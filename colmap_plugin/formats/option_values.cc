// SPDX-License-Identifier: BSD-3-Clause
#include "colmap_plugin/formats/option_values.h"

#include <algorithm>
#include <sstream>
#include <stdexcept>

namespace mvs {

std::string FormatDouble(double value) {
  std::ostringstream stream;
  stream.precision(17);
  stream << value;
  return stream.str();
}

std::vector<double> ParseNumberList(const std::string& text, const std::string& command, const std::string& option) {
  std::vector<double> values;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    size_t used = 0;
    try {
      values.push_back(std::stod(item, &used));
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != item.size())
      throw std::invalid_argument(command + ": bad number '" + item + "' in " + option);
  }
  // getline yields no item after a trailing comma.
  if (!text.empty() && text.back() == ',')
    throw std::invalid_argument(command + ": bad number '' (a trailing comma) in " + option);
  return values;
}

std::vector<std::string> SplitCommaList(const std::string& text) {
  std::vector<std::string> items;
  if (text.empty()) return items;
  constexpr const char* kWhiteSpace = " \t\r\n";
  size_t begin = 0;
  while (true) {
    const size_t end = std::min(text.find(',', begin), text.size());
    const size_t first = text.find_first_not_of(kWhiteSpace, begin);
    if (first >= end) {
      items.emplace_back();
    } else {
      items.push_back(text.substr(first, text.find_last_not_of(kWhiteSpace, end - 1) - first + 1));
    }
    if (end == text.size()) return items;
    begin = end + 1;
  }
}

std::vector<std::string> ParseNameList(const std::string& text, const std::string& command, const std::string& option) {
  std::vector<std::string> names = SplitCommaList(text);
  if (std::find(names.begin(), names.end(), std::string()) != names.end()) {
    throw std::invalid_argument(command + ": empty name in " + option + " '" + text + "'");
  }
  return names;
}

void CheckImageSizeLimit(int value, const std::string& command, const std::string& option) {
  if (value != -1 && value < 64)
    throw std::invalid_argument(command + ": " + option + " must be -1 or >= 64, got " + std::to_string(value));
}

void CheckDropWorstSources(int value, const std::string& command, const std::string& option) {
  if (value < -1)
    throw std::invalid_argument(command + ": " + option + " must be >= 0 (or -1: as the weights were trained), got " +
                                std::to_string(value));
}

std::string JoinFirst(const std::vector<std::string>& names, size_t limit) {
  std::string text;
  for (size_t i = 0; i < names.size() && i < limit; ++i) text += (i ? ", " : "") + names[i];
  if (names.size() > limit) text += ", ... (" + std::to_string(names.size() - limit) + " more)";
  return text;
}

}  // namespace mvs
