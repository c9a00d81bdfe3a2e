// SPDX-License-Identifier: BSD-3-Clause
#include "colmap_plugin/commands/command.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace mvs {

std::map<std::string, CommandInfo>& CommandRegistry() {
  static std::map<std::string, CommandInfo> registry;
  return registry;
}

boost::program_options::typed_value<double>* DoubleValue(double* target) {
  std::ostringstream text;
  text << *target;
  return boost::program_options::value<double>(target)->default_value(*target, text.str());
}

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

// " (did you mean --X?)" for the option name nearest to `name`, when one is near enough to be a typo.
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

// Stores the chosen preset's values after what the user gave: boost keeps the first explicit value of an option,
// so a given option wins and a preset value replaces only a default.
void StorePreset(const std::string& command, const OptionPresets& presets,
                 const boost::program_options::options_description& options,
                 boost::program_options::variables_map* vm) {
  namespace po = boost::program_options;
  if (!vm->count(presets.selector)) return;
  const std::string name = (*vm)[presets.selector].as<std::string>();
  const auto preset = presets.values.find(name);
  if (preset == presets.values.end()) {
    std::string known;
    for (const auto& [preset_name, unused] : presets.values) known += (known.empty() ? "" : " | ") + preset_name;
    throw std::invalid_argument(command + ": --" + presets.selector + " must be " + known + ", got '" + name + "'");
  }
  std::vector<std::string> words = {command};
  for (const auto& [option, value] : preset->second) {
    if (options.find_nothrow(option, /*approx=*/false) == nullptr) {
      throw std::logic_error("preset " + name + " sets --" + option + ", which " + command + " does not have");
    }
    words.push_back("--" + option);
    words.push_back(value);
  }
  std::vector<char*> argv;
  for (std::string& word : words) argv.push_back(word.data());
  po::store(po::command_line_parser(static_cast<int>(argv.size()), argv.data()).options(options).run(), *vm);
}

}  // namespace

bool ParseCommandOptions(const std::string& command, const std::string& summary,
                         boost::program_options::options_description& options, int argc, char** argv,
                         const OptionPresets* presets) {
  namespace po = boost::program_options;
  std::string project_path;
  po::options_description general("General");
  general.add_options()("help,h", "print the options with their defaults")(
      "project_path", po::value<std::string>(&project_path), "read options from this .ini file");
  po::options_description all;
  all.add(general).add(options);
  po::variables_map vm;
  po::parsed_options parsed(&all);
  try {
    // No guessing: a prefix (--PointMVSNet.num_thread) is a typo, not the option it starts.
    parsed = po::command_line_parser(argc, argv)
                 .options(all)
                 .style(po::command_line_style::default_style & ~po::command_line_style::allow_guessing)
                 .run();
  } catch (const po::unknown_option& error) {
    const std::string name = OptionName(error.get_option_name());
    throw std::invalid_argument(command + ": unknown option --" + name + NearestOptionHint(name, all) +
                                " (see --help)");
  }
  // Words that belong to no option: a list written with spaces, or a stray argument. Refused, not dropped.
  for (const po::option& option : parsed.options) {
    if (option.position_key >= 0 || option.string_key.empty()) {
      const std::string word = option.value.empty() ? "" : option.value.front();
      throw std::invalid_argument(command + ": unexpected argument '" + word +
                                  "' (every value follows its --option; lists are comma-separated without spaces)");
    }
  }
  po::store(parsed, vm);
  if (vm.count("help")) {
    std::cout << "Usage: colmap_pointmvsnet " << command << " [options]\n" << summary << "\n\n" << all << "\n";
    return false;
  }
  if (vm.count("project_path")) {
    const std::string path = vm["project_path"].as<std::string>();
    if (std::filesystem::is_directory(path)) {
      throw std::runtime_error(path + ": --project_path names a folder, not a project (.ini) file");
    }
    std::ifstream file(path);
    if (!file) throw std::runtime_error(path + ": cannot open the project (.ini) file");
    try {
      po::store(po::parse_config_file(file, options, /*allow_unregistered=*/false), vm);
    } catch (const po::unknown_option& error) {
      const std::string name = OptionName(error.get_option_name());
      throw std::invalid_argument(path + ": unknown option " + name + NearestOptionHint(name, all) +
                                  " (see colmap_pointmvsnet " + command + " --help)");
    }
  }
  if (presets != nullptr) StorePreset(command, *presets, options, &vm);
  po::notify(vm);
  return true;
}

}  // namespace mvs
