// colmap_pointmvsnet <command> [--Section.option value ...]: dense stereo for COLMAP workspaces.
#include "colmap_plugin/commands/command.h"

#include <exception>
#include <fstream>
#include <iostream>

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

}  // namespace mvs

namespace {

void PrintUsage() {
  std::cout << "colmap_pointmvsnet: learned dense stereo (Point-MVSNet) for COLMAP workspaces\n\n"
               "Usage: colmap_pointmvsnet <command> [options]   (each command takes --help)\n\nCommands:\n";
  for (const auto& [name, info] : mvs::CommandRegistry()) {
    std::cout << "  " << name << std::string(name.size() < 22 ? 22 - name.size() : 1, ' ') << info.summary
              << "\n";
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || std::string(argv[1]) == "help" || std::string(argv[1]) == "-h" ||
      std::string(argv[1]) == "--help") {
    PrintUsage();
    return argc < 2 ? 1 : 0;
  }
  const std::string command = argv[1];
  const auto it = mvs::CommandRegistry().find(command);
  if (it == mvs::CommandRegistry().end()) {
    std::cerr << "ERROR: unknown command '" << command << "'\n";
    PrintUsage();
    return 1;
  }
  try {
    return it->second.run(argc - 1, argv + 1);
  } catch (const boost::program_options::error& e) {
    std::cerr << "ERROR: " << command << ": " << e.what() << " (see --help)\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "ERROR: " << e.what() << "\n";
    return 1;
  }
}
