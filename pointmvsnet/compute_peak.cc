#include "pointmvsnet/compute_peak.h"

#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <thread>

namespace mvs {

ComputePeak MeasureMatmulPeak(int matrix_size, int repeats, int num_threads) {
  ComputePeak peak;
  peak.matrix_size = matrix_size;
  peak.num_threads = num_threads > 0 ? num_threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  torch::set_num_threads(peak.num_threads);
  torch::NoGradGuard no_grad;
  torch::manual_seed(0);
  const torch::Tensor a = torch::randn({matrix_size, matrix_size}), b = torch::randn({matrix_size, matrix_size});
  torch::Tensor c = torch::mm(a, b);  // warm-up
  double best = 0;
  for (int i = 0; i < repeats; ++i) {
    const auto start = std::chrono::steady_clock::now();
    c = torch::mm(a, b);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    best = std::max(best, 2.0 * matrix_size * matrix_size * static_cast<double>(matrix_size) / seconds / 1e9);
  }
  peak.gflops = best;
  return peak;
}

}  // namespace mvs
