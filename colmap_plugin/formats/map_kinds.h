// SPDX-License-Identifier: BSD-3-Clause
// The kinds of depth map a dense workspace holds (stereo/depth_maps/<name>.<kind>.bin, and the normal maps of
// the same kind), one list in code that patch_match_stereo writes by and the geometric filter reads by:
// "photometric" (a method's maps, the filter's input), "geometric" (the filter's output), and the candidates, the
// further maps of a view the filter chooses from per pixel: "unrefined" (the network's depth before the photometric
// refinement, when kept), the plane sweeps "sweep", "sweep_1", "sweep_2", ... and any kind a method registers.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace mvs {

inline constexpr char kPhotometricMapKind[] = "photometric";
inline constexpr char kGeometricMapKind[] = "geometric";
inline constexpr char kUnrefinedMapKind[] = "unrefined";
// The k-th plane sweep candidate: "sweep" (k = 0, the --PlaneSweep.* window), then "sweep_1", "sweep_2", ...
std::string SweepMapKind(size_t k);
// The sweeps patch_match_stereo writes by default (the window and two further shares).
inline constexpr size_t kDefaultNumSweepCandidates = 3;

// Whether `kind` names a candidate map (a misspelt one would silently select no map).
bool IsCandidateMapKind(const std::string& kind);
// "unrefined", the first `num_sweeps` sweeps, then the registered kinds in their order: the filter's default list
// with the stereo's default 3 sweeps.
std::vector<std::string> CandidateMapKinds(size_t num_sweeps);

// Registers a further candidate kind for as long as the object lives: a method's own further map, which the
// filter's default list then reads. The name is lower-case letters, digits and '_', and no kind yet.
class CandidateMapKindRegistration {
 public:
  explicit CandidateMapKindRegistration(std::string kind);
  ~CandidateMapKindRegistration();
  CandidateMapKindRegistration(const CandidateMapKindRegistration&) = delete;
  CandidateMapKindRegistration& operator=(const CandidateMapKindRegistration&) = delete;

 private:
  std::string kind_;
};

}  // namespace mvs
