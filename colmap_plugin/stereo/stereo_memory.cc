// SPDX-License-Identifier: BSD-3-Clause
#include "colmap_plugin/stereo/stereo_memory.h"

#include "pointmvsnet/depth_estimator.h"
#include "pointmvsnet/methods/depth_method.h"

#include <sys/resource.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>

namespace mvs {
namespace {

// The model's constants, fitted to peaks measured with /usr/bin/time on this project's 2-core machine
// (docs/benchmark.md, "Memory"). With the network: the process with its libraries; a pixel of the maps (the
// refinement's and the filter's buffers, the candidates, the images at full size); a pixel of the images the network
// and the sweeps work on (feature pyramids); the coarse stage per plane and cell (its volume and the U-Net's
// activations); a point of the last PointFlow iteration's tile (hypotheses x pixels, at most the tile's
// chunk_points). The plane_sweep method: the process; a pixel of the maps; a pixel of the sweep's images; a further
// window's sweep per pixel of them.
constexpr double kProcessBytes = 220e6;
constexpr double kBytesPerMapPixel = 325;
constexpr double kBytesPerWorkingPixel = 40;
constexpr double kNetworkBytesPerPlaneCell = 850;
constexpr double kBytesPerFlowPoint = 2000;
constexpr double kSweepOnlyProcessBytes = 180e6;
constexpr double kSweepOnlyBytesPerMapPixel = 75;
constexpr double kSweepOnlyBytesPerWorkingPixel = 180;
constexpr double kSweepOnlyBytesPerFurtherWindowPixel = 95;

double Pixels(const cv::Size& size) { return static_cast<double>(size.width) * size.height; }

// Reads "Key:   123 kB" from /proc/meminfo text.
int64_t MeminfoBytes(const std::string& text, const std::string& key) {
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(key + ":", 0) != 0) continue;
    long long kb = -1;
    if (std::sscanf(line.c_str() + key.size() + 1, "%lld", &kb) == 1 && kb >= 0) return kb * 1024;
  }
  return -1;
}

int64_t MappedBytesNow() {
  std::ifstream in("/proc/self/status");
  std::stringstream text;
  text << in.rdbuf();
  return MeminfoBytes(text.str(), "VmSize");
}

}  // namespace

int64_t EstimateViewPeakBytes(const StereoOptions& options, int width, int height, int num_views) {
  const double map_pixels = Pixels(NetworkImageSize(width, height, options.max_image_size));
  const cv::Size network_size = NetworkImageSize(width, height, options.NetworkMaxImageSize(width, height));
  const double sweep_pixels = Pixels(NetworkImageSize(width, height, options.SweepMaxImageSize(width, height)));
  const double views = std::max(2, num_views);
  // The sweeps hold every plane's NCC maps only for the semi-global aggregation or when asked to.
  const bool sweep_volumes = options.PlaneSweep().sweep.semi_global || options.PlaneSweep().sweep.hold_cost_volumes;
  const double sweep_planes =
      DepthMethodTraitsOf(options.method).learned ? options.CandidateSweepNumPlanes() : options.SweepNumPlanes();
  const double sweep_volume_bytes = sweep_volumes ? 4.0 * sweep_planes * sweep_pixels * 2 : 0.0;
  const double view_share = (1 + views) / 6;           // the fit's 5 views: images and pyramids grow with the views
  if (!DepthMethodTraitsOf(options.method).learned) {  // a classical method: images, its sweeps, the maps
    const double further_windows =
        DepthMethodTraitsOf(options.method).sweeps_planes ? options.PlaneSweep().extra_window_shares.size() : 0;
    return static_cast<int64_t>(
        kSweepOnlyProcessBytes +
        (kSweepOnlyBytesPerMapPixel * map_pixels +
         (kSweepOnlyBytesPerWorkingPixel + kSweepOnlyBytesPerFurtherWindowPixel * further_windows) * sweep_pixels) *
            view_share +
        sweep_volume_bytes);
  }
  // The coarse stage's grid: the network's image decimated to coarse_max_image_size, padded to multiples of 64, at
  // 1/8.
  const int factor = CoarseDownscale(network_size, options.coarse_max_image_size);
  const double coarse_width = (network_size.width / factor + 63) / 64 * 64,
               coarse_height = (network_size.height / factor + 63) / 64 * 64;
  const double cells = coarse_width / 8 * coarse_height / 8;
  const double network_bytes = kNetworkBytesPerPlaneCell * options.num_depth_planes * cells;  // any view count
  // The last PointFlow iteration works at 1/8, 1/4 or 1/2 of the network's image, its tile of 5 hypotheses a pixel
  // bounded by chunk_points.
  const int last_scale = 8 >> (std::clamp(options.num_iterations, 1, 3) - 1);
  const double flow_points =
      std::min<double>(5.0 * (network_size.width / last_scale) * (network_size.height / last_scale),
                       static_cast<double>(kDefaultFlowChunkPoints));
  const double working_pixels = std::max(Pixels(network_size), options.sweep_candidate ? sweep_pixels : 0.0);
  const double sweeps = options.sweep_candidate ? sweep_volume_bytes : 0.0;
  return static_cast<int64_t>(kProcessBytes +
                              (kBytesPerMapPixel * map_pixels + kBytesPerWorkingPixel * working_pixels) * view_share +
                              network_bytes + kBytesPerFlowPoint * flow_points + sweeps);
}

int64_t MachineMemory::UsableBytes() const {
  int64_t usable = available_bytes >= 0 ? available_bytes : total_bytes;
  if (address_space_left_bytes >= 0)
    usable = usable < 0 ? address_space_left_bytes : std::min(usable, address_space_left_bytes);
  return usable;
}

MachineMemory ReadMachineMemory() {
  MachineMemory memory;
  std::ifstream in("/proc/meminfo");
  std::stringstream text;
  text << in.rdbuf();
  memory.total_bytes = MeminfoBytes(text.str(), "MemTotal");
  memory.available_bytes = MeminfoBytes(text.str(), "MemAvailable");
  rlimit limit{};
  if (getrlimit(RLIMIT_AS, &limit) == 0 && limit.rlim_cur != RLIM_INFINITY) {
    const int64_t mapped = std::max<int64_t>(0, MappedBytesNow());
    memory.address_space_left_bytes = std::max<int64_t>(0, static_cast<int64_t>(limit.rlim_cur) - mapped);
  }
  return memory;
}

std::string FormatBytes(int64_t bytes) {
  char text[32];
  if (bytes >= 1000000000)
    std::snprintf(text, sizeof(text), "%.1f GB", bytes / 1e9);
  else
    std::snprintf(text, sizeof(text), "%.0f MB", bytes / 1e6);
  return text;
}

std::string ViewMemoryProblem(const StereoOptions& options, const std::string& view_name, int width, int height,
                              int num_views, const MachineMemory& memory) {
  const int64_t usable = memory.UsableBytes();
  if (usable < 0) return "";  // nothing known about the machine: nothing to refuse on
  const int64_t needed = EstimateViewPeakBytes(options, width, height, num_views);
  if (needed <= usable) return "";
  const cv::Size size = NetworkImageSize(width, height, options.max_image_size);
  std::ostringstream message;
  message << view_name << " (" << size.width << "x" << size.height << ", " << num_views << " views";
  if (DepthMethodTraitsOf(options.method).learned) message << ", " << options.num_depth_planes << " planes";
  message << ") needs about " << FormatBytes(needed)
          << " (estimated), more than this machine can give: " << FormatBytes(usable);
  if (memory.address_space_left_bytes >= 0 && memory.address_space_left_bytes == usable) {
    message << " of address space left under its limit (ulimit -v)";
  } else {
    message << " available of " << FormatBytes(memory.total_bytes);
  }
  message << ". Lower --PatchMatchStereo.max_image_size";
  if (DepthMethodTraitsOf(options.method).learned) message << " or --PointMVSNet.num_depth_planes";
  message << ", or run on a larger machine; --PatchMatchStereo.check_memory 0 skips this check";
  return message.str();
}

}  // namespace mvs
