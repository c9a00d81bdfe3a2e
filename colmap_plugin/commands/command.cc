#include "colmap_plugin/commands/command.h"

#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>

namespace mvs {

std::map<std::string, CommandInfo>& CommandRegistry() {
  static std::map<std::string, CommandInfo> registry;
  return registry;
}

bool ParseCommandOptions(const std::string& command, const std::string& summary,
                         boost::program_options::options_description& options, int argc, char** argv) {
  namespace po = boost::program_options;
  std::string project_path;
  po::options_description general("General");
  general.add_options()("help,h", "print the options with their defaults")(
      "project_path", po::value<std::string>(&project_path), "read options from this .ini file");
  po::options_description all;
  all.add(general).add(options);
  po::variables_map vm;
  po::store(po::parse_command_line(argc, argv, all), vm);
  if (vm.count("help")) {
    std::cout << "Usage: colmap_pointmvsnet " << command << " [options]\n" << summary << "\n\n" << all << "\n";
    return false;
  }
  if (vm.count("project_path")) {
    const std::string path = vm["project_path"].as<std::string>();
    std::ifstream file(path);
    if (!file) throw std::runtime_error(path + ": cannot open the project (.ini) file");
    po::store(po::parse_config_file(file, options, /*allow_unregistered=*/true), vm);
  }
  po::notify(vm);
  return true;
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

void CheckImageSizeLimit(int value, const std::string& command, const std::string& option) {
  if (value != -1 && value < 64)
    throw std::invalid_argument(command + ": " + option + " must be -1 or >= 64, got " + std::to_string(value));
}

void CheckDropWorstSources(int value, const std::string& command, const std::string& option) {
  if (value < -1)
    throw std::invalid_argument(command + ": " + option +
                                " must be >= 0 (or -1: as the weights were trained), got " + std::to_string(value));
}

}  // namespace mvs
