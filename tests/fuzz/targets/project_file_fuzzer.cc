// SPDX-License-Identifier: BSD-3-Clause
// Project (.ini) files: StoreProjectFile over options of every value type the commands use, then notify (which
// checks nothing more here: no option is required).
#include "colmap_plugin/commands/project_file.h"
#include "tests/fuzz/targets/fuzz_reader.h"

#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace po = boost::program_options;
  int max_image_size = -1;
  double window_share = 0.03;
  bool geom_consistency = true;
  std::string image_names, method = "point_mvsnet";
  po::options_description options("fuzz");
  // clang-format off
  options.add_options()
      ("image_names", po::value<std::string>(&image_names))
      ("PatchMatchStereo.max_image_size", po::value<int>(&max_image_size)->default_value(max_image_size))
      ("PatchMatchStereo.geom_consistency", po::value<bool>(&geom_consistency)->default_value(geom_consistency))
      ("PatchMatchStereo.method", po::value<std::string>(&method)->default_value(method))
      ("PlaneSweep.window_share", po::value<double>(&window_share)->default_value(window_share));
  // clang-format on
  mvs::fuzz::ParseOrThrowRuntimeError(data, size, [&](const std::string& text) {
    po::variables_map vm;
    mvs::StoreProjectFile(text, mvs::fuzz::kFuzzSource, "patch_match_stereo", options, &vm);
    po::notify(vm);
  });
  return 0;
}
