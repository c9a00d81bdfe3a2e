// SPDX-License-Identifier: BSD-3-Clause
// This CPU's achievable floating-point rate, measured with a large float32 matrix product through the same
// LibTorch build the network uses (the benchmark compares every stage with it).
#pragma once

#include <string>

namespace mvs {

struct ComputePeak {
  double gflops = 0;  // best of the repeats, 2 n^3 / seconds / 1e9
  int matrix_size = 0;
  int num_threads = 0;
};

// n x n times n x n, `repeats` times after one warm-up; num_threads 0: hardware concurrency.
ComputePeak MeasureMatmulPeak(int matrix_size = 2048, int repeats = 5, int num_threads = 0);

// Which library's sgemm_ this process calls, against the one the system's libblas.so.3 gives (on Debian the
// alternatives choice, OpenBLAS when libopenblas0-pthread is installed). They differ when a library linked
// directly, such as ATLAS's libf77blas, shadows it: LibTorch's matrix products then run several times slower.
struct BlasLibraries {
  std::string used;    // empty: no sgemm_ in the process
  std::string system;  // empty: libblas.so.3 is not loaded
  bool Shadowed() const { return !used.empty() && !system.empty() && used != system; }
};
BlasLibraries FindBlasLibraries();

}  // namespace mvs
