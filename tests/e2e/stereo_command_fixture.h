// SPDX-License-Identifier: BSD-3-Clause
// The fixture of the patch_match_stereo tests: a small synthetic workspace made once per suite, random
// (seeded) weights of a small network, and copies of the workspace per test.
#pragma once

#include "colmap_plugin/formats/testing/temp_dir.h"
#include "colmap_plugin/stereo/stereo_runner.h"
#include "pointmvsnet/depth_estimator.h"
#include "tests/e2e/e2e_support.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <string>

namespace mvs {

inline const std::string kBinary = PluginBinary();

inline DepthEstimatorOptions SmallNetwork() {
  DepthEstimatorOptions options;
  options.network.num_depth_planes = 16;
  options.network.flow_scales = {0.125, 0.25};
  options.network.flow_step_fractions = {1.0, 0.5};
  return options;
}

inline StereoOptions SmallStereo(const std::string& workspace, const std::string& weights) {
  StereoOptions options;
  options.workspace_path = workspace;
  options.weights_path = weights;
  options.num_depth_planes = 16;
  options.num_iterations = 2;
  options.num_source_views = 2;
  options.geometric.verbose = false;
  return options;
}

// patch_match_stereo with the small network of SmallNetwork().
inline std::string SmallCommand(const std::string& workspace, const std::string& weights) {
  return kBinary + " patch_match_stereo --workspace_path " + workspace + " --PointMVSNet.weights_path " + weights +
         " --PointMVSNet.num_depth_planes 16 --PointMVSNet.num_iterations 2 --PointMVSNet.num_source_views 2";
}

// How many map files (*.bin) the workspace's stereo folder holds.
inline size_t CountMapFiles(const std::string& workspace) {
  size_t count = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(workspace + "/stereo")) {
    count += entry.is_regular_file() && entry.path().extension() == ".bin";
  }
  return count;
}

// Maps of every view, as bytes, to compare runs exactly.
inline std::map<std::string, std::string> MapBytes(const std::string& workspace_path) {
  std::map<std::string, std::string> bytes;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(workspace_path + "/stereo")) {
    if (entry.is_regular_file() && entry.path().extension() == ".bin") {
      bytes[std::filesystem::relative(entry.path(), workspace_path).string()] = ReadFileBytes(entry.path().string());
    }
  }
  return bytes;
}

class StereoCommand : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = new TempDir();
    SmallNetwork().Check();
    weights_ = *root_ / "random.weights";
    DepthEstimator::CreateRandom(SmallNetwork(), 42)->SaveWeights(weights_);
    template_workspace_ = MakeSyntheticWorkspace(*root_ / "template");
  }
  static void TearDownTestSuite() { delete root_; }

  // A fresh copy of the template workspace.
  std::string CopyWorkspace(const std::string& name) {
    const std::string path = *root_ / name;
    std::filesystem::remove_all(path);
    std::filesystem::copy(template_workspace_, path, std::filesystem::copy_options::recursive);
    return path;
  }

  static inline TempDir* root_ = nullptr;
  static inline std::string weights_;
  static inline std::string template_workspace_;
};

}  // namespace mvs
