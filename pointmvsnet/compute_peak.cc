// SPDX-License-Identifier: BSD-3-Clause
#include "pointmvsnet/compute_peak.h"

#include <torch/torch.h>

#include <dlfcn.h>
#include <stdlib.h>

#include <algorithm>
#include <chrono>
#include <thread>

namespace mvs {

ComputePeak MeasureMatmulPeak(int matrix_size, int repeats, int num_threads) {
  ComputePeak peak;
  peak.matrix_size = matrix_size;
  peak.num_threads =
      num_threads > 0 ? num_threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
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

namespace {

std::string LibraryOf(void* symbol) {
  Dl_info info;
  if (symbol == nullptr || dladdr(symbol, &info) == 0 || info.dli_fname == nullptr) return "";
  char* resolved = realpath(info.dli_fname, nullptr);  // through the alternatives' symbolic links
  const std::string path = resolved != nullptr ? resolved : info.dli_fname;
  free(resolved);
  return path;
}

}  // namespace

BlasLibraries FindBlasLibraries() {
  BlasLibraries libraries;
  libraries.used = LibraryOf(dlsym(RTLD_DEFAULT, "sgemm_"));
  if (void* handle = dlopen("libblas.so.3", RTLD_LAZY | RTLD_NOLOAD)) {
    libraries.system = LibraryOf(dlsym(handle, "sgemm_"));
    dlclose(handle);
  }
  return libraries;
}

}  // namespace mvs
