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

boost::program_options::typed_value<double>* DoubleValue(double* target) {
  std::ostringstream text;
  text << *target;
  return boost::program_options::value<double>(target)->default_value(*target, text.str());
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

}  // namespace mvs
