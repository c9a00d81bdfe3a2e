// SPDX-License-Identifier: BSD-3-Clause
#include "colmap_plugin/stereo/stereo_memory.h"

#include "pointmvsnet/methods/depth_method.h"

#include <gtest/gtest.h>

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

// Peaks measured with /usr/bin/time (docs/benchmark.md, "Memory"): the estimate may err high, by at most 40 %,
// and never low by more than 5 %.
TEST(StereoMemory, TheEstimateCoversTheMeasuredPeaks) {
  struct Measured {
    const char* what;
    std::string method;
    int width, height, planes;
    bool network_only;
    double megabytes;
    WorkingResolution working = {1.0, -1, 320};  // the network's and the sweeps' (scale 1: at the maps' size)
  };
  const std::vector<Measured> measured = {
      {"defaults 320x240", "point_mvsnet", 320, 240, 96, false, 506},
      {"defaults 640x480", "point_mvsnet", 640, 480, 96, false, 848},
      {"defaults 1920x1080", "point_mvsnet", 1920, 1080, 96, false, 1417},
      {"defaults 2832x2128, every stage at full size", "point_mvsnet", 2832, 2128, 96, false, 3721},
      {"defaults 2832x2128, network and sweeps at 1280", "point_mvsnet", 2832, 2128, 96, false, 3336, {1.0, 1280, 320}},
      {"network 320x240, 1536 planes", "point_mvsnet", 320, 240, 1536, true, 1886},
      {"network 640x480, 384 planes", "point_mvsnet", 640, 480, 384, true, 2034},
      {"network 640x480, 1536 planes", "point_mvsnet", 640, 480, 1536, true, 6923},
      {"plane sweep 640x480", "plane_sweep", 640, 480, 48, false, 293},
  };
  for (const Measured& m : measured) {
    StereoOptions options;
    options.method = m.method;
    options.num_depth_planes = m.planes;
    if (m.network_only) options.sweep_candidate = false;
    options.network_working = options.sweep_working = m.working;
    const double estimate = EstimateViewPeakBytes(options, m.width, m.height, 5) / 1e6;
    EXPECT_GE(estimate, 0.95 * m.megabytes) << m.what;
    EXPECT_LE(estimate, 1.4 * m.megabytes) << m.what;
  }
  // The coarse volume grows with the planes; max_image_size shrinks the view.
  StereoOptions options;
  const int64_t base = EstimateViewPeakBytes(options, 640, 480, 5);
  options.num_depth_planes = 192;
  EXPECT_GT(EstimateViewPeakBytes(options, 640, 480, 5), base + 300000000);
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
