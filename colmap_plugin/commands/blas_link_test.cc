// SPDX-License-Identifier: BSD-3-Clause
#include "pointmvsnet/compute_peak.h"

#include <gtest/gtest.h>

namespace mvs {
namespace {

// This test binary links what colmap_pointmvsnet links (mvs_commands, Ceres included). With
// libatlas-base-dev installed, Ceres' BLAS search used to put ATLAS's libf77blas first on the link line, and
// every sgemm_ of LibTorch went to ATLAS instead of the system's OpenBLAS.
TEST(BlasLink, MatrixProductsUseTheSystemBlas) {
  const BlasLibraries blas = FindBlasLibraries();
  ASSERT_FALSE(blas.used.empty()) << "no sgemm_ in a process linked with LibTorch";
  if (blas.system.empty()) GTEST_SKIP() << "libblas.so.3 is not loaded in this process";
  EXPECT_FALSE(blas.Shadowed()) << "sgemm_ comes from " << blas.used << ", not from the system's " << blas.system;
}

}  // namespace
}  // namespace mvs
