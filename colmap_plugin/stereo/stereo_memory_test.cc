// SPDX-License-Identifier: BSD-3-Clause
#include "colmap_plugin/stereo/stereo_memory.h"

#include "pointmvsnet/methods/depth_method.h"

#include <gtest/gtest.h>

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

namespace mvs {
namespace {

// A classical method of this test only: registered with the default traits (not learned, not the plane sweep).
class ConstantDepth : public DepthMethod {
 public:
  DepthEstimate Estimate(const InputView&, const std::vector<InputView>&, double, double) const override { return {}; }
  std::string Description() const override { return "constant depth"; }
};
std::unique_ptr<DepthMethod> CreateConstantDepth(const DepthMethodOptions&) {
  return std::make_unique<ConstantDepth>();
}
MVS_REGISTER_DEPTH_METHOD("constant_depth", CreateConstantDepth);

// A method's memory follows what it says it is, not its name: a classical method other than the plane sweep holds
// no network (it was estimated as the network when the estimate checked for the name "plane_sweep").
TEST(StereoMemory, AClassicalMethodIsEstimatedWithoutTheNetwork) {
  StereoOptions classical, sweep, network;
  classical.method = "constant_depth";
  sweep.method = "plane_sweep";
  EXPECT_EQ(EstimateViewPeakBytes(classical, 640, 480, 5), EstimateViewPeakBytes(sweep, 640, 480, 5));
  EXPECT_LT(2 * EstimateViewPeakBytes(classical, 640, 480, 5), EstimateViewPeakBytes(network, 640, 480, 5));
  MachineMemory memory;
  memory.total_bytes = 24000000000;
  memory.available_bytes = 100000000;  // too little for any view: the message names no network planes
  const std::string problem = ViewMemoryProblem(classical, "a.png", 640, 480, 5, memory);
  EXPECT_NE(problem.find("a.png (640x480, 5 views)"), std::string::npos) << problem;
  EXPECT_EQ(problem.find("planes"), std::string::npos) << problem;
}

// Peaks of one view with 4 sources, measured with /usr/bin/time (docs/benchmark.md, "Memory"): the estimate errs
// high, by at most 35 %, and never low.
TEST(StereoMemory, TheEstimateCoversTheMeasuredPeaks) {
  const WorkingResolution maps_size = {1.0, -1, 320};  // the network and the sweeps at the maps' size
  struct Measured {
    const char* what;
    int width, height;
    double megabytes;
    std::function<void(StereoOptions*)> configure;
  };
  const auto preset_quality = [](StereoOptions* o) {
    o->num_iterations = 3;
    o->refinement.steps_per_side = 24;
    o->adapt_crop_share = 1;
  };
  const auto network_alone = [&](int planes, bool at_maps_size) {
    return [=](StereoOptions* o) {
      o->sweep_candidate = false;
      o->num_depth_planes = planes;
      if (at_maps_size) o->network_working = maps_size;
    };
  };
  const auto plane_sweep = [](int further_windows) {
    return [=](StereoOptions* o) {
      o->method = "plane_sweep";
      if (further_windows) o->MutablePlaneSweep().extra_window_shares = {0.014, 0.048};
    };
  };
  const auto none = [](StereoOptions*) {};
  const std::vector<Measured> measured = {
      {"defaults 640x480", 640, 480, 386, none},
      {"defaults 320x240", 320, 240, 337, none},
      {"defaults 1920x1080", 1920, 1080, 1177, none},
      {"defaults 2832x2128", 2832, 2128, 2841, none},
      {"every stage at the maps' size 640x480", 640, 480, 737,
       [&](StereoOptions* o) {
         o->network_working = maps_size;
         o->MutablePlaneSweep().working = maps_size;
       }},
      {"every stage at the maps' size 2832x2128", 2832, 2128, 2830,
       [&](StereoOptions* o) {
         o->network_working = maps_size;
         o->MutablePlaneSweep().working = maps_size;
       }},
      {"three iterations 640x480", 640, 480, 539, [](StereoOptions* o) { o->num_iterations = 3; }},
      {"three iterations 1920x1080", 1920, 1080, 1186, [](StereoOptions* o) { o->num_iterations = 3; }},
      {"adaptation on whole views 640x480", 640, 480, 384, [](StereoOptions* o) { o->adapt_crop_share = 1; }},
      {"quality 640x480", 640, 480, 570, preset_quality},
      {"quality 1920x1080", 1920, 1080, 1371, preset_quality},
      {"the network alone at the maps' size, 640x480, 384 planes", 640, 480, 2012, network_alone(384, true)},
      {"the network alone at the maps' size, 640x480, 1536 planes", 640, 480, 6802, network_alone(1536, true)},
      {"the network alone, 320x240, 1536 planes", 320, 240, 1848, network_alone(1536, false)},
      {"plane sweep 640x480", 640, 480, 200, plane_sweep(0)},
      {"plane sweep 1920x1080", 1920, 1080, 394, plane_sweep(0)},
      {"plane sweep 2832x2128", 2832, 2128, 770, plane_sweep(0)},
      {"plane sweep at the maps' size 640x480", 640, 480, 239,
       [](StereoOptions* o) {
         o->method = "plane_sweep";
         o->MutablePlaneSweep().working = {1.0, -1, 320};
       }},
      {"fast 640x480", 640, 480, 214, plane_sweep(2)},
      {"fast 1920x1080", 1920, 1080, 480, plane_sweep(2)},
      {"fast 2832x2128", 2832, 2128, 981, plane_sweep(2)},
  };
  for (const Measured& m : measured) {
    StereoOptions options;
    m.configure(&options);
    const double estimate = EstimateViewPeakBytes(options, m.width, m.height, 5) / 1e6;
    EXPECT_GE(estimate, m.megabytes) << m.what;
    EXPECT_LE(estimate, 1.35 * m.megabytes) << m.what;
  }
  // The coarse volume grows with the planes (at the network's working size: 320x240 for these maps, 96 more
  // planes of 40x32 cells); a working size below the maps' lowers the estimate; max_image_size shrinks the view.
  StereoOptions options;
  const int64_t base = EstimateViewPeakBytes(options, 640, 480, 5);
  options.num_depth_planes = 192;
  EXPECT_GT(EstimateViewPeakBytes(options, 640, 480, 5), base + 90000000);
  StereoOptions at_maps_size;
  at_maps_size.network_working = maps_size;
  at_maps_size.MutablePlaneSweep().working = maps_size;
  EXPECT_GT(EstimateViewPeakBytes(at_maps_size, 1920, 1080, 5), EstimateViewPeakBytes(StereoOptions(), 1920, 1080, 5));
  options.num_depth_planes = 96;
  options.max_image_size = 320;
  EXPECT_EQ(EstimateViewPeakBytes(options, 640, 480, 5), EstimateViewPeakBytes(StereoOptions(), 320, 240, 5));
}

TEST(StereoMemory, AViewThatCannotFitIsNamedWithBothFigures) {
  MachineMemory memory;
  memory.total_bytes = 24000000000;
  memory.available_bytes = 20000000000;
  StereoOptions options;
  EXPECT_EQ(ViewMemoryProblem(options, "a.png", 640, 480, 5, memory), "");
  options.num_depth_planes = 100000;
  const std::string problem = ViewMemoryProblem(options, "a.png", 640, 480, 5, memory);
  EXPECT_NE(problem.find("a.png (640x480, 5 views, 100000 planes) needs about"), std::string::npos) << problem;
  EXPECT_NE(problem.find("more than this machine can give: 20.0 GB available of 24.0 GB"), std::string::npos)
      << problem;
  memory.address_space_left_bytes = 1000000000;
  options.num_depth_planes = 1536;
  EXPECT_NE(ViewMemoryProblem(options, "a.png", 640, 480, 5, memory).find("1.0 GB of address space left"),
            std::string::npos);
  memory = MachineMemory();  // nothing known: nothing refused
  EXPECT_EQ(ViewMemoryProblem(options, "a.png", 640, 480, 5, memory), "");
}

TEST(StereoMemory, ReadsThisMachineAndItsAddressSpaceLimit) {
  const MachineMemory here = ReadMachineMemory();
  EXPECT_GT(here.total_bytes, 100000000);
  EXPECT_GT(here.available_bytes, 0);
  EXPECT_LE(here.available_bytes, here.total_bytes);
  // In a child under a limit 300 MB above what it maps: about 300 MB left.
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    const MachineMemory before = ReadMachineMemory();
    if (before.address_space_left_bytes >= 0) _exit(2);  // already limited: cannot test here
    FILE* status = std::fopen("/proc/self/status", "r");
    long long vm_kb = 0;
    char line[256];
    while (status != nullptr && std::fgets(line, sizeof(line), status))
      if (std::sscanf(line, "VmSize: %lld kB", &vm_kb) == 1) break;
    if (status != nullptr) std::fclose(status);
    rlimit limit{};
    limit.rlim_cur = limit.rlim_max = static_cast<rlim_t>(vm_kb * 1024 + 300000000);
    if (setrlimit(RLIMIT_AS, &limit) != 0) _exit(3);
    const MachineMemory limited = ReadMachineMemory();
    const bool ok = limited.address_space_left_bytes > 250000000 && limited.address_space_left_bytes < 310000000 &&
                    limited.UsableBytes() == limited.address_space_left_bytes;
    _exit(ok ? 0 : 1);
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
}

}  // namespace
}  // namespace mvs
