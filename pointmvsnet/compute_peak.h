// This CPU's achievable floating-point rate, measured with a large float32 matrix product through the same
// LibTorch build the network uses (the benchmark compares every stage with it).
#pragma once

namespace mvs {

struct ComputePeak {
  double gflops = 0;   // best of the repeats, 2 n^3 / seconds / 1e9
  int matrix_size = 0;
  int num_threads = 0;
};

// n x n times n x n, `repeats` times after one warm-up; num_threads 0: hardware concurrency.
ComputePeak MeasureMatmulPeak(int matrix_size = 2048, int repeats = 5, int num_threads = 0);

}  // namespace mvs
