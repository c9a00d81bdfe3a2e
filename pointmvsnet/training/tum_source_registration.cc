// SPDX-License-Identifier: BSD-3-Clause
#include "pointmvsnet/training/tum_source_registration.h"

#include "evaluation/photometric_pose_refinement.h"
#include "evaluation/statistics.h"
#include "pointmvsnet/training/real_scenes.h"

#include <cstdio>
#include <stdexcept>

namespace mvs {

void RegisterSources(TrainingSample* sample, const std::string& where, TumRegistration* registration) {
  std::vector<PhotometricPoseRefinementResult> results;
  try {
    results = RegisterSourcePoses(sample, where);
  } catch (const std::invalid_argument& error) {
    throw std::runtime_error(std::string(error.what()) + " (--Evaluate.tum_register_poses 0 skips it)");
  }
  for (const PhotometricPoseRefinementResult& refined : results) {
    registration->rotation_deg.push_back(refined.rotation_change_deg);
    registration->translation_mm.push_back(1000 * refined.translation_change);
    registration->residual_before.push_back(refined.initial_residual);
    registration->residual_after.push_back(refined.final_residual);
    std::printf(
        "Registered a source of %s: pose moved %.2f deg and %.1f mm, median residual %.1f -> %.1f grey "
        "levels\n",
        where.c_str(), refined.rotation_change_deg, 1000 * refined.translation_change, refined.initial_residual,
        refined.final_residual);
  }
  std::fflush(stdout);
}

std::string RegistrationText(bool registered, const TumRegistration& registration) {
  if (!registered) return "Source poses as given (not registered to the images).";
  char text[512];
  std::snprintf(text, sizeof(text),
                "Source poses registered to the images through the Kinect depth (photometric least squares, "
                "evaluation/photometric_pose_refinement.h): median change %.2f deg and %.1f mm, median residual "
                "%.1f -> %.1f grey levels.",
                Median(registration.rotation_deg), Median(registration.translation_mm),
                Median(registration.residual_before), Median(registration.residual_after));
  return text;
}

}  // namespace mvs
