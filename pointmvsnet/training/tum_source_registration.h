// SPDX-License-Identifier: BSD-3-Clause
// evaluate_network's registration of the TUM source poses to the images (RegisterSourcePoses, real_scenes.h),
// with what it moved for the table's note.
#pragma once

#include "pointmvsnet/training/training_data.h"

#include <string>
#include <vector>

namespace mvs {

// What registering the source poses changed, one entry per registered source.
struct TumRegistration {
  std::vector<double> rotation_deg, translation_mm, residual_before, residual_after;
};

// Registers every source pose of `sample` to its images, prints a line per source and appends what moved to
// *registration; `where` names the data in errors and progress.
void RegisterSources(TrainingSample* sample, const std::string& where, TumRegistration* registration);

// The table note's words on the poses (medians over the registered sources).
std::string RegistrationText(bool registered, const TumRegistration& registration);

}  // namespace mvs
