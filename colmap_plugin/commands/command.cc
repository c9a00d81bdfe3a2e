// SPDX-License-Identifier: BSD-3-Clause
#include "colmap_plugin/commands/command.h"

#include "colmap_plugin/commands/option_hints.h"
#include "colmap_plugin/commands/project_file.h"

#include <algorithm>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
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

void PrintUsage(const std::string& description) {
  std::cout << ProgramName() << ": " << description << "\n\nUsage: " << ProgramName()
            << " <command> [options]   (each command takes --help)\n\nCommands:\n";
  for (const auto& [name, info] : CommandRegistry()) {
    std::cout << "  " << name << std::string(name.size() < 22 ? 22 - name.size() : 1, ' ') << info.summary << "\n";
  }
}

}  // namespace

int RunCommandLine(const std::string& program, const std::string& description, int argc, char** argv) {
  SetProgramName(program);
  if (argc < 2 || std::string(argv[1]) == "help" || std::string(argv[1]) == "-h" || std::string(argv[1]) == "--help") {
    PrintUsage(description);
    return argc < 2 ? 1 : 0;
  }
  // `--version` as COLMAP users expect it: the `version` command with its defaults.
  const std::string command = std::string(argv[1]) == "--version" ? "version" : argv[1];
  const auto it = CommandRegistry().find(command);
  if (it == CommandRegistry().end()) {
    std::cerr << "ERROR: unknown command '" << command << "'\n";
    PrintUsage(description);
    return 1;
  }
  try {
    return it->second.run(argc - 1, argv + 1);
  } catch (const boost::program_options::error& e) {
    bool has_percent = false;
    for (int i = 1; i < argc; ++i) has_percent = has_percent || std::strchr(argv[i], '%') != nullptr;
    std::cerr << "ERROR: " << command << ": " << ProgramOptionsMessage(e, has_percent) << " (see --help)\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "ERROR: " << e.what() << "\n";
    return 1;
  }
}

bool ParseCommandOptions(const std::string& command, const std::string& summary,
                         boost::program_options::options_description& options, int argc, char** argv,
                         const OptionPresets* presets) {
  namespace po = boost::program_options;
  std::string project_path;
  po::options_description general("General");
  // clang-format off
  general.add_options()("help,h", "print the options with their defaults")(
      "project_path", po::value<std::string>(&project_path), "read options from this .ini file");
  // clang-format on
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
    std::cout << "Usage: " << ProgramName() << " " << command << " [options]\n" << summary << "\n\n" << all << "\n";
    return false;
  }
  if (vm.count("project_path")) {
    const std::string path = vm["project_path"].as<std::string>();
    if (std::filesystem::is_directory(path)) {
      throw std::runtime_error(path + ": --project_path names a folder, not a project (.ini) file");
    }
    std::ifstream file(path, std::ios::binary);
    if (!file) throw std::runtime_error(path + ": cannot open the project (.ini) file");
    const std::string text((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
    if (file.bad()) throw std::runtime_error(path + ": cannot read the project (.ini) file");
    StoreProjectFile(text, path, command, options, &vm);
  }
  if (presets != nullptr) StorePreset(command, *presets, options, &vm);
  po::notify(vm);
  return true;
}

}  // namespace mvs
