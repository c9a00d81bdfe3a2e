// SPDX-License-Identifier: BSD-3-Clause
// What `evaluate_depth` prints of a workspace's depth maps against ground truth: a row per view (optional), the
// pooled row, the pooled whole pixel counts (for scripts that pool several workspaces exactly) and which views
// lacked a map or ground truth.
#pragma once

#include "colmap_plugin/formats/workspace.h"
#include "evaluation/depth_metrics.h"

#include <string>

namespace mvs {

// Throws std::runtime_error naming the first missing map when no view with ground truth has an `input_type` map.
void CheckSomeViewHasDepthMaps(const WorkspaceDepthEvaluation& result, const Workspace& workspace,
                               const std::string& input_type);

std::string WorkspaceDepthReport(const WorkspaceDepthEvaluation& result, const DepthEvaluationOptions& options,
                                 const std::string& input_type, bool per_view);

}  // namespace mvs
