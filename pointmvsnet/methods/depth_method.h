// SPDX-License-Identifier: BSD-3-Clause
// Dense stereo methods behind one interface: the depth (and confidences) of a reference view from source views
// within a depth range. `patch_match_stereo --PatchMatchStereo.method <name>` chooses one by name; each method
// registers itself, its factory and its traits in its own file (point_mvsnet_method.cc, plane_sweep_method.cc)
// and reads its own options group, which it may declare on the command line beside itself too
// (method_options_section.h: the plane sweep's --PlaneSweep.*), so a third method is one new file
// (tests/e2e/fronto_parallel_method.cc).
#pragma once

#include "pointmvsnet/depth_estimator.h"

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <typeindex>
#include <vector>

namespace mvs {

// What the methods take: one options group per method, each a struct declared beside its method
// (PointMVSNetMethodOptions in point_mvsnet_method.h, PlaneSweepMethodOptions in plane_sweep_method.h), held by
// type, so that a method adds its group without this header knowing it. A method reads its own group; a group not
// set reads as its defaults.
class DepthMethodOptions {
 public:
  template <typename Group>
  void Set(Group group) {
    groups_[std::type_index(typeid(Group))] = std::make_shared<Group>(std::move(group));
  }
  template <typename Group>
  const Group& Get() const {
    const auto found = groups_.find(std::type_index(typeid(Group)));
    if (found != groups_.end()) return *static_cast<const Group*>(found->second.get());
    static const Group defaults{};
    return defaults;
  }
  // The group itself, to change in place, its defaults first when not set: what a command line parses values into
  // (method_options_section.h). A group that copies of these options share is copied first, so that a change here
  // changes no other copy.
  template <typename Group>
  Group& Mutable() {
    std::shared_ptr<void>& group = groups_[std::type_index(typeid(Group))];
    if (!group)
      group = std::make_shared<Group>();
    else if (group.use_count() > 1)
      group = std::make_shared<Group>(*static_cast<const Group*>(group.get()));
    return *static_cast<Group*>(group.get());
  }

 private:
  std::map<std::type_index, std::shared_ptr<void>> groups_;
};

class DepthMethod {
 public:
  virtual ~DepthMethod() = default;
  virtual DepthEstimate Estimate(const InputView& reference, const std::vector<InputView>& sources, double depth_min,
                                 double depth_max) const = 0;
  virtual std::string Description() const = 0;  // one line for the log: what runs, on which device
  // Whether patch_match_stereo refines this method's maps photometrically (photometric_refinement.h): a method
  // whose depth is robust but coarse gains from it; an NCC method would only search its own cost again.
  virtual bool RefinedPhotometrically() const { return false; }
};

using DepthMethodFactory = std::function<std::unique_ptr<DepthMethod>(const DepthMethodOptions&)>;

// What the pipeline asks of a method by name, before or without creating it, in place of checks on its name. A
// method registers them beside its factory; the defaults describe a classical method that needs nothing else.
struct DepthMethodTraits {
  // A learned network: it reads a weights file (whose hash each view's record holds), runs on --PointMVSNet.device,
  // adapts its batch-norm statistics to the workspace, and its memory is the network's.
  bool learned = false;
  // The NCC plane sweep itself: its further windows (--PlaneSweep.extra_window_shares) come from the same pass as its
  // map, and its record holds the sweep's settings.
  bool sweeps_planes = false;
};

// Throws std::invalid_argument listing the known names for an unknown one.
std::unique_ptr<DepthMethod> CreateDepthMethod(const std::string& name, const DepthMethodOptions& options);
std::vector<std::string> DepthMethodNames();  // sorted
bool IsDepthMethod(const std::string& name);
// Throws std::invalid_argument as CreateDepthMethod for an unknown name.
DepthMethodTraits DepthMethodTraitsOf(const std::string& name);

struct DepthMethodRegistrar {
  DepthMethodRegistrar(const std::string& name, DepthMethodFactory factory, DepthMethodTraits traits = {});
};

// MVS_REGISTER_DEPTH_METHOD(name, factory) or MVS_REGISTER_DEPTH_METHOD(name, factory, traits).
#define MVS_REGISTER_DEPTH_METHOD(name, factory, ...) \
  static ::mvs::DepthMethodRegistrar mvs_depth_method_registrar_##factory(name, factory, ##__VA_ARGS__)

}  // namespace mvs
