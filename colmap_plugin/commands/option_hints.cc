// SPDX-License-Identifier: BSD-3-Clause
#include "colmap_plugin/commands/option_hints.h"

#include <algorithm>
#include <string>
#include <vector>

namespace mvs {
namespace {

std::string& MutableProgramName() {
  static std::string name = "colmap_pointmvsnet";
  return name;
}

}  // namespace

const std::string& ProgramName() { return MutableProgramName(); }

void SetProgramName(const std::string& name) { MutableProgramName() = name; }

namespace {

size_t EditDistance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diagonal = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

}  // namespace

std::string NearestOptionHint(const std::string& name, const boost::program_options::options_description& options) {
  std::string best;
  size_t best_distance = std::max<size_t>(3, name.size() / 4) + 1;
  for (const auto& option : options.options()) {
    const std::string candidate = option->long_name();
    const size_t distance = EditDistance(name, candidate);
    if (distance < best_distance) {
      best_distance = distance;
      best = candidate;
    }
  }
  return best.empty() ? "" : " (did you mean --" + best + "?)";
}

std::string OptionName(const std::string& text) {
  size_t start = 0;
  while (start < text.size() && text[start] == '-') ++start;
  const size_t equals = text.find('=');
  return text.substr(start, equals == std::string::npos ? std::string::npos : equals - start);
}

std::string ProgramOptionsMessage(const boost::program_options::error& error, bool input_has_percent) {
  namespace po = boost::program_options;
  const auto* named = dynamic_cast<const po::error_with_option_name*>(&error);
  if (!input_has_percent || named == nullptr) return error.what();
  const std::string option = named->get_option_name();
  if (dynamic_cast<const po::invalid_config_file_syntax*>(&error) != nullptr)
    return "a line is neither \"[Section]\" nor \"name=value\"";
  if (dynamic_cast<const po::multiple_occurrences*>(&error) != nullptr) return option + " is given more than once";
  if (dynamic_cast<const po::validation_error*>(&error) != nullptr) return "the value of " + option + " is not valid";
  return "cannot read option " + option;
}

}  // namespace mvs
