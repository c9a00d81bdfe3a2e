// SPDX-License-Identifier: BSD-3-Clause
// colmap_pointmvsnet_research benchmark_network: its options, then RunNetworkBenchmark
// (pointmvsnet/research/network_benchmark.h).
#include "colmap_plugin/commands/command.h"
#include "pointmvsnet/research/network_benchmark.h"

#include <string>

namespace mvs {
namespace {

constexpr const char* kSummary =
    "benchmark the network per stage (time, peak memory, MACs, GFLOP/s vs a matmul peak) at given image sizes";

int RunBenchmarkNetwork(int argc, char** argv) {
  namespace po = boost::program_options;
  NetworkBenchmarkOptions options;
  po::options_description description("Benchmark");
  // clang-format off
  description.add_options()
      ("Benchmark.sizes", po::value(&options.sizes)->default_value(options.sizes), "image sizes WxH, comma separated")
      ("Benchmark.num_views", po::value(&options.num_views)->default_value(options.num_views), "reference + sources")
      ("Benchmark.num_depth_planes", po::value(&options.num_depth_planes)->default_value(options.num_depth_planes), "D")
      ("Benchmark.num_iterations", po::value(&options.num_iterations)->default_value(options.num_iterations),
       "PointFlow iterations of the test schedule (1/8, 1/4, 1/2, 1)")
      ("Benchmark.coarse_max_image_size",
       po::value(&options.coarse_max_image_size)->default_value(options.coarse_max_image_size),
       "longest side the coarse stage sees (-1 = the full image); sizes above it are also run without the limit")
      ("Benchmark.chunk_points", po::value(&options.chunk_points)->default_value(options.chunk_points),
       "points per PointFlow tile")
      ("Benchmark.num_threads", po::value(&options.num_threads)->default_value(options.num_threads), "0: all cores")
      ("Benchmark.weights_path", po::value(&options.weights_path)->default_value(""), "weights file (empty: random)")
      ("Benchmark.drop_worst_sources",
       po::value(&options.drop_worst_sources)->default_value(options.drop_worst_sources),
       "worst-matching sources left out per sample (-1: as the weights file says); when > 0 the plain variance "
       "runs too, as the baseline")
      ("Benchmark.markdown_path", po::value(&options.markdown_path)->default_value(""), "also write the tables here")
      ("Benchmark.bfloat16", po::value(&options.bfloat16)->default_value(options.bfloat16),
       "PointFlow's products in bfloat16: 1, 0, or -1 where the CPU has AVX512_BF16 (the reference never)")
      ("Benchmark.repeats", po::value(&options.repeats)->default_value(options.repeats),
       "measured calls of each estimator (after the warm-up); the tables give the median times")
      ("Benchmark.reference", po::value(&options.reference)->default_value(options.reference),
       "also run the tensor path the CPU kernels replace, the reference of the ratios")
      ("Benchmark.warmup", po::value(&options.warmup)->default_value(options.warmup),
       "estimate each size once before the measured run (reports both)")
      ("Benchmark.classical_stages", po::value(&options.classical_stages)->default_value(options.classical_stages),
       "also time the plane sweep and the photometric refinement that patch_match_stereo runs beside the network, "
       "on the same scene: all threads against one, the baseline");
  // clang-format on
  if (!ParseCommandOptions("benchmark_network", kSummary, description, argc, argv)) return 0;
  RunNetworkBenchmark(options);
  return 0;
}

}  // namespace

MVS_REGISTER_COMMAND("benchmark_network", RunBenchmarkNetwork, kSummary);

}  // namespace mvs
