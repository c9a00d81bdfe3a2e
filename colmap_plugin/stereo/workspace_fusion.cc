// SPDX-License-Identifier: BSD-3-Clause
#include "colmap_plugin/stereo/workspace_fusion.h"

#include "fusion_bridge/normals.h"

#include <filesystem>
#include <iomanip>
#include <iostream>
#include <vector>

namespace mvs {

namespace {

void PrintHeading(const std::string& title) {
  std::cout << "\n==============================================================================\n"
            << title << "\n==============================================================================\n";
}

}  // namespace

bool CheckEveryViewHasMaps(const Workspace& workspace, const std::string& type, bool allow_partial) {
  const std::vector<PatchMatchEntry> entries = workspace.ReadPatchMatchEntries();
  std::vector<std::string> without;
  for (const PatchMatchEntry& entry : entries) {
    if (!std::filesystem::exists(workspace.DepthMapPath(entry.reference, type))) without.push_back(entry.reference);
  }
  std::cout << entries.size() - without.size() << " of " << entries.size() << " views of "
            << workspace.PatchMatchConfigPath() << " have " << type << " depth maps";
  if (without.empty()) {
    std::cout << std::endl;
    return true;
  }
  std::cout << "; without: ";
  for (size_t i = 0; i < without.size() && i < 5; ++i) std::cout << (i ? ", " : "") << without[i];
  if (without.size() > 5) std::cout << " and " << without.size() - 5 << " more";
  std::cout << std::endl;
  if (allow_partial) {
    std::cout << "Going on with the views that have them (--allow_partial 1)" << std::endl;
    return true;
  }
  std::cerr << "ERROR: " << without.size() << " views have no " << type
            << " depth maps, so the result would cover part of the workspace: run patch_match_stereo on them, or "
               "pass --allow_partial 1 for a partial result"
            << std::endl;
  return false;
}

void PrintGeometricFilterSummary(const GeometricFilterResult& result) {
  size_t input = 0, kept = 0;
  for (const GeometricFilterViewResult& view : result.views) {
    input += view.num_input;
    kept += view.num_kept;
  }
  std::cout << "Geometric filter kept " << kept << " of " << input << " depths (" << std::fixed << std::setprecision(1)
            << (input > 0 ? 100.0 * kept / input : 0.0) << " %) in " << result.views.size() << " views"
            << std::defaultfloat << std::endl;
  std::cout << "Elapsed time: " << std::fixed << std::setprecision(3) << result.seconds / 60.0 << " [minutes]"
            << std::defaultfloat << std::endl;
}

int FilterWorkspace(const std::string& workspace_path, const GeometricFilterOptions& filter, bool allow_partial) {
  PrintHeading("Geometric filter");
  const Workspace workspace(workspace_path, /*check_images=*/false);
  if (!CheckEveryViewHasMaps(workspace, filter.input_type, allow_partial)) return 2;
  const GeometricFilterResult result = GeometricFilter(workspace, filter);
  const std::vector<std::string> fused = WriteWorkspaceFusionConfig(workspace, filter.output_type);
  std::cout << "Wrote " << workspace.FusionConfigPath() << " (" << fused.size() << " images)" << std::endl;
  PrintGeometricFilterSummary(result);
  return 0;
}

int FuseWorkspace(WorkspaceFusionOptions o) {
  StereoFusionOptions& fusion = o.fusion;
  fusion.workspace_path = o.workspace_path;
  if (fusion.output_path.empty()) fusion.output_path = (std::filesystem::path(o.workspace_path) / "fused.ply").string();
  fusion.input_type = o.geometric ? o.filter.output_type : o.filter.input_type;
  fusion.Check();
  CheckColmapRuns(fusion.colmap_path);          // before the filter rewrites any map
  const Workspace workspace(o.workspace_path);  // fusion reads the images for colours: check they exist
  if (!CheckEveryViewHasMaps(workspace, o.filter.input_type, o.allow_partial)) return 2;
  PrintHeading(o.geometric ? "Geometric filter" : "Normal maps");
  if (o.geometric) {
    PrintGeometricFilterSummary(GeometricFilter(workspace, o.filter));
  } else {
    const int written = WriteMissingNormalMaps(workspace, fusion.input_type, o.filter.normals);
    std::cout << "Computed " << written << " missing normal maps" << std::endl;
  }
  const std::vector<std::string> fused = WriteWorkspaceFusionConfig(workspace, fusion.input_type);
  std::cout << "Wrote " << workspace.FusionConfigPath() << " (" << fused.size() << " images)" << std::endl;
  PrintHeading("Stereo fusion (colmap stereo_fusion)");
  const StereoFusionResult result = RunColmapStereoFusion(fusion);
  std::cout << "Fused " << result.num_points << " points into " << fusion.output_path << " in " << std::fixed
            << std::setprecision(1) << result.seconds << " s" << std::defaultfloat << std::endl;
  return 0;
}

}  // namespace mvs
