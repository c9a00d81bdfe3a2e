// SPDX-License-Identifier: BSD-3-Clause
#include "pointmvsnet/research/commands/fused_comparison.h"

#include "colmap_plugin/commands/command.h"
#include "colmap_plugin/commands/fusion_options.h"
#include "colmap_plugin/commands/stereo_options.h"
#include "colmap_plugin/formats/key_value_file.h"
#include "colmap_plugin/formats/ply.h"
#include "colmap_plugin/formats/workspace.h"
#include "colmap_plugin/stereo/import_depth_maps.h"
#include "colmap_plugin/stereo/stereo_runner.h"
#include "colmap_plugin/stereo/workspace_fusion.h"
#include "evaluation/cloud_metrics.h"
#include "evaluation/depth_metrics.h"
#include "fusion_bridge/colmap_fusion.h"
#include "fusion_bridge/geometric_filter.h"
#include "fusion_bridge/subprocess.h"
#include "pointmvsnet/research/fused_comparison_table.h"
#include "pointmvsnet/research/known_pose_sfm.h"
#include "pointmvsnet/research/real_scene_export.h"
#include "pointmvsnet/research/scratch_workspace.h"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>

namespace mvs {

const char* const kWithoutNetworkMethod = "sweeps and choice, network's map removed";

namespace fs = std::filesystem;

bool ComparisonMethod::IsPlaneSweep() const {
  for (size_t i = 0; i + 1 < options.size(); ++i) {
    if (options[i] == "--PatchMatchStereo.method" && options[i + 1] == "plane_sweep") return true;
  }
  return false;
}

void FusedComparisonOptions::Check() const {
  const auto fail = [](const std::string& what) { throw std::invalid_argument("compare_fused: " + what); };
  if (!fs::is_directory(data_path)) fail("--input_path " + data_path + ": no such folder");
  if (output_path.empty()) fail("--output_path is empty");
  if (!fs::is_regular_file(weights_path)) fail("--PointMVSNet.weights_path " + weights_path + ": no such file");
  if (thresholds.empty()) fail("--Comparison.thresholds is empty");
  for (const double t : thresholds) {
    if (!(t > 0)) fail("--Comparison.thresholds must be > 0");
  }
  if (methods.empty()) fail("no method to compare");
  for (const ComparisonMethod& method : methods) {
    if (method.name.empty()) fail("a method without a name");
    if (method.name == kWithoutNetworkMethod) fail("'" + method.name + "' is the without-network row set's name");
  }
  for (size_t i = 0; i < methods.size(); ++i) {
    for (size_t j = i + 1; j < methods.size(); ++j) {
      if (methods[i].name == methods[j].name) fail("two methods are named '" + methods[i].name + "'");
    }
  }
  if (without_network && methods.front().IsPlaneSweep()) fail("the without-network rows need the network first");
}

namespace {

// std::cout into a log file while a library function prints its progress.
class CoutToFile {
 public:
  explicit CoutToFile(const fs::path& path) : file_(path), previous_(std::cout.rdbuf(file_.rdbuf())) {}
  ~CoutToFile() {
    std::cout.flush();
    std::cout.rdbuf(previous_);
  }
  std::ostream& log() { return file_; }

 private:
  std::ofstream file_;
  std::streambuf* previous_;
};

std::vector<char*> Argv(std::vector<std::string>& words) {
  std::vector<char*> argv;
  for (std::string& word : words) argv.push_back(word.data());
  return argv;
}

// The --GeometricFilter.* options among `options` (pairs), as geometric_filter takes them.
std::vector<std::string> FilterOptionsOf(const std::vector<std::string>& options) {
  std::vector<std::string> filter;
  for (size_t i = 0; i + 1 < options.size(); ++i) {
    if (options[i].rfind("--GeometricFilter.", 0) == 0) {
      filter.push_back(options[i]);
      filter.push_back(options[++i]);
    }
  }
  return filter;
}

// geometric_filter with these options on `workspace`, its output in `log`; false (and why, in the log) on failure.
bool RunGeometricFilter(const fs::path& workspace, std::vector<std::string> options, const fs::path& log) {
  CoutToFile output(log);
  try {
    std::vector<std::string> words = {"geometric_filter"};
    words.insert(words.end(), options.begin(), options.end());
    std::vector<char*> argv = Argv(words);
    boost::program_options::options_description description("Options");
    FilterCommandOptions filter;
    filter.Add(&description);
    ParseCommandOptions("geometric_filter", "", description, static_cast<int>(argv.size()), argv.data());
    filter.Finish("geometric_filter");
    return FilterWorkspace(workspace.string(), filter.filter, /*allow_partial=*/true) == 0;
  } catch (const std::exception& error) {
    output.log() << "ERROR: " << error.what() << "\n";
    std::cerr << "   geometric_filter failed: " << error.what() << std::endl;  // cout goes to the log here
    return false;
  }
}

// COLMAP's stereo_fusion of `workspace` into <workspace>/fused.ply, min_num_pixels 2 (3-6 views a scene).
bool Fuse(const fs::path& workspace, const std::string& input_type, const std::string& colmap_path) {
  StereoFusionOptions fusion;
  fusion.colmap_path = colmap_path;
  fusion.workspace_path = workspace.string();
  fusion.output_path = (workspace / "fused.ply").string();
  fusion.input_type = input_type;
  fusion.min_num_pixels = 2;
  fusion.min_num_points = 0;  // an empty cloud is a result (no precision, nothing recalled), not a failure
  std::ofstream log(workspace / "stereo_fusion.log");
  try {
    log << RunColmapStereoFusion(fusion).log;
    return true;
  } catch (const std::exception& error) {
    log << error.what() << "\n";
    std::cout << "   stereo_fusion failed: " << error.what() << std::endl;
    return false;
  }
}

class Comparison {
 public:
  explicit Comparison(const FusedComparisonOptions& options) : o_(options) {}

  void RunScene(int index) {
    const fs::path scene = fs::path(o_.output_path) / ("scene_" + std::to_string(index));
    fs::create_directories(scene);
    {
      CoutToFile log(scene / "export.log");
      RealSceneExportOptions exported;
      exported.input_path = o_.data_path;
      exported.output_path = (scene / "scene").string();
      exported.index = index;
      exported.register_poses = o_.register_poses;
      RunRealSceneExport(exported);
    }
    index_ = index;
    name_ = KeyValueFileValue((scene / "scene" / "gt" / "scene_info.txt").string(), "scene");
    views_ = static_cast<int>(KeyValueFileNumber((scene / "scene" / "gt" / "scene_info.txt").string(), "num_views"));
    dense_ = scene / "dense";
    std::cout << "== Scene " << index << ": " << name_ << " (" << views_ << " views), COLMAP SfM with the known poses"
              << std::endl;
    try {
      KnownPoseSfmOptions sfm;
      sfm.scene_path = (scene / "scene").string();
      sfm.output_path = dense_.string();
      sfm.colmap_path = o_.colmap_path;
      CoutToFile log(scene / "sfm.log");
      TriangulateKnownPoses(sfm);
    } catch (const std::exception& error) {
      std::cout << "   SfM failed: " << error.what() << std::endl;
      return FailScene("failed: SfM");
    }
    std::cout << "== Scene " << index << ": seen surface (the ground-truth depth through COLMAP fusion)" << std::endl;
    const fs::path gt = scene / "gt";
    MakeScratchWorkspace(dense_.string(), gt.string());
    // The reference keeps the normals it was first measured with (dense 7x7 plane fits): fusion merges by normals,
    // so the seen-surface cloud, and every score against it, would change with the product's normal default.
    NormalMapOptions normals;
    normals.window_radius = 3;
    normals.window_step = 1;
    bool gt_ok = false;
    try {
      CoutToFile log(gt / "import.log");
      ImportDepthMaps(Workspace(gt.string(), /*check_images=*/false), (dense_ / "gt" / "depth_maps").string(),
                      /*overwrite=*/true, normals);
      gt_ok = Fuse(gt, "photometric", o_.colmap_path) && ReadPlyVertexCount((gt / "fused.ply").string()) > 0;
    } catch (const std::exception& error) {
      std::cout << "   " << error.what() << std::endl;
    }
    if (!gt_ok) {
      std::cout << "   ground-truth fusion failed (logs in " << gt.string() << ")" << std::endl;
      return FailScene("failed: ground-truth fusion");
    }
    gt_cloud_ = ReadPly((gt / "fused.ply").string()).vertices;
    std::cout << "   " << gt_cloud_.size() << " seen-surface points" << std::endl;
    std::cout << "== Scene " << index << ": stereo" << std::endl;
    for (size_t m = 0; m < o_.methods.size(); ++m) {
      RunMethod(o_.methods[m]);
      if (m == 0 && o_.without_network) RunWithoutNetwork(scene / WorkspaceName(o_.methods[0].name));
    }
  }

  std::string Tables() const {
    std::vector<std::string> methods;
    for (const ComparisonMethod& method : o_.methods) methods.push_back(method.name);
    if (o_.without_network) methods.insert(methods.begin() + 1, kWithoutNetworkMethod);
    const std::string summary = SummaryTable(rows_, pixels_, methods, o_.thresholds);
    const std::string fused = FusedTable(rows_, methods, o_.thresholds);
    const std::string pixels = PixelTable(pixels_);
    const fs::path out(o_.output_path);
    std::ofstream(out / "summary_table.md") << summary;
    std::ofstream(out / "fused_real_table.md") << fused;
    std::ofstream(out / "pixel_real_table.md") << pixels;
    std::ostringstream text;
    text << summary << "\nPer scene (precision, recall and F against the Kinect depth fused by COLMAP, min_num_pixels "
         << "2):\n\n"
         << fused << "\nPer pixel, every view's maps against its Kinect depth, pooled over the scenes (within: of the "
         << "predicted pixels; the last column of the ground-truth pixels):\n\n"
         << pixels;
    return text.str();
  }

 private:
  static std::string WorkspaceName(std::string name) {
    for (char& c : name) {
      if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '.') c = '_';
    }
    return name;
  }

  void FailScene(const std::string& why) {
    for (const ComparisonMethod& method : o_.methods) Fail(method.name, why);
    if (o_.without_network) Fail(kWithoutNetworkMethod, why);
  }

  void Fail(const std::string& method, const std::string& why) {
    FusedRow row;
    row.method = method;
    row.scene_index = index_;
    row.scene_name = name_;
    row.views = views_;
    row.status = why;
    rows_.push_back(row);
  }

  // The maps of `map_type` in `workspace` against the Kinect depth, as one pixel row labelled `label`.
  void ScorePixels(const fs::path& workspace, const std::string& map_type, const std::string& method,
                   const std::string& label) {
    DepthEvaluationOptions evaluation;
    evaluation.relative_thresholds = {0.01, 0.02, 0.05};
    try {
      const WorkspaceDepthEvaluation result = EvaluateWorkspaceDepthMaps(
          Workspace(workspace.string(), /*check_images=*/false), (dense_ / "gt").string(), map_type, evaluation);
      PixelRow row;
      row.method = method;
      row.map = label;
      row.scene_index = index_;
      row.gt_pixels = static_cast<int64_t>(result.overall.num_gt_valid);
      row.predicted_pixels = static_cast<int64_t>(result.overall.num_predicted);
      for (int k = 0; k < 3; ++k) {
        row.within[k] = std::llround(result.overall.accurate_fraction_relative[k] *
                                     static_cast<double>(result.overall.num_predicted));
      }
      pixels_.push_back(row);
    } catch (const std::exception& error) {
      std::cout << "   " << method << ", " << label << ": not scored per pixel: " << error.what() << std::endl;
    }
  }

  // patch_match_stereo with the method's options (the weights added unless it names its own) in this process.
  bool RunStereo(const fs::path& workspace, const ComparisonMethod& method, double* seconds) {
    std::vector<std::string> words = {"patch_match_stereo", "--workspace_path", workspace.string()};
    bool own_weights = false;
    for (const std::string& word : method.options) own_weights = own_weights || word == "--PointMVSNet.weights_path";
    if (!own_weights) words.insert(words.end(), {"--PointMVSNet.weights_path", o_.weights_path});
    words.insert(words.end(), method.options.begin(), method.options.end());
    words.insert(words.end(), o_.stereo_options.begin(), o_.stereo_options.end());
    CoutToFile log(workspace / "stereo.log");
    try {
      std::vector<char*> argv = Argv(words);
      boost::program_options::options_description description("Options");
      StereoCommandOptions stereo;
      stereo.Add(&description);
      ParseCommandOptions("patch_match_stereo", "", description, static_cast<int>(argv.size()), argv.data(),
                          &StereoCommandOptions::Presets());
      stereo.Finish("patch_match_stereo");
      const auto start = std::chrono::steady_clock::now();
      const StereoReport report = mvs::RunStereo(stereo.stereo);
      *seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      PrintStereoReport(report);
      return report.ExitCode() == 0;
    } catch (const std::exception& error) {
      log.log() << "ERROR: " << error.what() << "\n";
      return false;
    }
  }

  void RunMethod(const ComparisonMethod& method) {
    const fs::path workspace = dense_.parent_path() / WorkspaceName(method.name);
    MakeScratchWorkspace(dense_.string(), workspace.string());
    double seconds = 0;
    if (!RunStereo(workspace, method, &seconds)) {
      std::cout << "   " << method.name << ": stereo failed (log: " << (workspace / "stereo.log").string() << ")"
                << std::endl;
      return Fail(method.name, "failed: stereo");
    }
    if (method.IsPlaneSweep()) {
      ScorePixels(workspace, "photometric", method.name, "photometric");
    } else {
      ScoreNetworkPixels(workspace, method);
    }
    FuseAndScore(workspace, method.name, seconds);
  }

  // The network's refined, unrefined and per-pixel chosen maps.
  void ScoreNetworkPixels(const fs::path& workspace, const ComparisonMethod& method) {
    ScorePixels(workspace, "photometric", method.name, "refined (photometric)");
    std::vector<fs::path> inputs;  // the filter's: each view's photometric map and its candidates
    bool unrefined = false, any_candidate = false;
    for (const auto& entry : fs::directory_iterator(workspace / "stereo" / "depth_maps")) {
      const std::string name = entry.path().filename().string();
      if (name.size() < 4 || name.substr(name.size() - 4) != ".bin") continue;
      if (name.find(".geometric.bin") != std::string::npos) continue;
      if (name.find(".photometric.bin") == std::string::npos) {
        unrefined = unrefined || name.find(".unrefined.bin") != std::string::npos;
        any_candidate = true;
      }
      inputs.push_back(entry.path());
    }
    if (unrefined) ScorePixels(workspace, "unrefined", method.name, "before the refinement");
    if (!any_candidate) return;
    // The geometric filter's per-pixel choice without its removal (min_num_consistent 0), in a scratch copy.
    const fs::path chosen = workspace.string() + ".chosen";
    MakeScratchWorkspace(dense_.string(), chosen.string());
    for (const fs::path& input : inputs) fs::copy_file(input, chosen / "stereo" / "depth_maps" / input.filename());
    std::vector<std::string> options = method.options;
    options.insert(options.end(), o_.stereo_options.begin(), o_.stereo_options.end());
    std::vector<std::string> filter = FilterOptionsOf(options);
    filter.insert(filter.end(), {"--GeometricFilter.min_num_consistent", "0",
                                 "--GeometricFilter.many_sources_min_num_consistent", "0"});
    if (RunGeometricFilter(chosen, filter, chosen / "filter.log")) {
      ScorePixels(chosen, "geometric", method.name, "chosen per pixel (unfiltered)");
    }
    fs::remove_all(chosen);
  }

  // The defaults' maps of this scene without the network's, re-filtered.
  void RunWithoutNetwork(const fs::path& defaults) {
    const fs::path workspace = dense_.parent_path() / "without_network";
    if (!fs::exists(defaults / "stereo.log")) return Fail(kWithoutNetworkMethod, "failed: no defaults run");
    MakeScratchWorkspace(dense_.string(), workspace.string());
    const fs::path maps = defaults / "stereo" / "depth_maps";
    for (const auto& entry : fs::directory_iterator(maps)) {
      const std::string name = entry.path().filename().string();
      const size_t sweep = name.find(".sweep.bin");
      if (sweep != std::string::npos) {
        fs::copy_file(entry.path(), workspace / "stereo" / "depth_maps" / (name.substr(0, sweep) + ".photometric.bin"));
      } else if (name.find(".sweep_") != std::string::npos) {
        fs::copy_file(entry.path(), workspace / "stereo" / "depth_maps" / name);
      }
    }
    for (const auto& entry : fs::directory_iterator(defaults / "stereo" / "confidence_maps")) {
      fs::copy_file(entry.path(), workspace / "stereo" / "confidence_maps" / entry.path().filename());
    }
    if (!RunGeometricFilter(workspace, {}, workspace / "filter.log")) {
      return Fail(kWithoutNetworkMethod, "failed: geometric_filter");
    }
    ScorePixels(workspace, "photometric", kWithoutNetworkMethod, "photometric");
    FuseAndScore(workspace, kWithoutNetworkMethod, 0);
  }

  // The fused maps per pixel, then fused by COLMAP and scored: one row.
  void FuseAndScore(const fs::path& workspace, const std::string& method, double seconds) {
    ScorePixels(workspace, "geometric", method, "geometric (fused)");
    if (!Fuse(workspace, "geometric", o_.colmap_path)) return Fail(method, "failed: fusion");
    FusedRow row;
    row.method = method;
    row.scene_index = index_;
    row.scene_name = name_;
    row.views = views_;
    row.gt_points = static_cast<int64_t>(gt_cloud_.size());
    row.seconds = seconds;
    const std::vector<Eigen::Vector3f> cloud = ReadPly((workspace / "fused.ply").string()).vertices;
    row.points = static_cast<int64_t>(cloud.size());
    for (const double threshold : o_.thresholds) {
      if (cloud.empty()) {  // nothing fused: no precision, nothing recalled
        row.scores.push_back(FusedScore{false, 0, 0, 0});
        continue;
      }
      const CloudMetrics m = EvaluatePointCloud(cloud, gt_cloud_, threshold);
      row.scores.push_back(FusedScore{true, 100 * m.precision, 100 * m.recall, 100 * m.fscore});
    }
    rows_.push_back(row);
    std::cout << "   " << method << ": " << row.points << " points, " << seconds << " s for " << views_ << " views"
              << std::endl;
  }

  const FusedComparisonOptions& o_;
  std::vector<FusedRow> rows_;
  std::vector<PixelRow> pixels_;
  int index_ = 0;
  std::string name_;
  int views_ = 0;
  fs::path dense_;
  std::vector<Eigen::Vector3f> gt_cloud_;
};

}  // namespace

std::string RunFusedComparison(const FusedComparisonOptions& options) {
  options.Check();
  CheckColmapRuns(options.colmap_path);
  std::vector<int> scenes = options.scenes;
  const int available = CountRealScenes(options.data_path, 3);
  if (scenes.empty()) {
    for (int i = 0; i < available; ++i) scenes.push_back(i);
  }
  for (const int index : scenes) {
    if (index < 0 || index >= available) {
      throw std::invalid_argument("compare_fused: --Comparison.scenes: " + options.data_path + " has scenes 0-" +
                                  std::to_string(available - 1) + ", not " + std::to_string(index));
    }
  }
  fs::remove_all(options.output_path);
  fs::create_directories(options.output_path);
  Comparison comparison(options);
  for (const int index : scenes) comparison.RunScene(index);
  return comparison.Tables();
}

}  // namespace mvs
