// SPDX-License-Identifier: BSD-3-Clause
// A small seedable random source whose sequence is the same on every platform and standard library
// (std:: distributions are implementation-defined), so one seed gives identical scenes everywhere.
#pragma once

#include <cstdint>
#include <string>

namespace mvs {

// Mixes a seed with a stream tag: independent streams (geometry, cameras, noise of view i) stay stable
// when another part of the options changes.
uint64_t MixSeed(uint64_t seed, uint64_t stream);

// 64-bit FNV-1a of a string; stable across runs and platforms.
uint64_t StableHash(const std::string& text);

class Random {
 public:
  explicit Random(uint64_t seed) : state_(seed) {}

  uint64_t NextU64();
  double Uniform();                      // [0, 1)
  double Uniform(double lo, double hi);  // [lo, hi)
  int UniformInt(int lo, int hi);        // [lo, hi], both included
  double Normal(double mean = 0.0, double stddev = 1.0);
  bool Bernoulli(double p) { return Uniform() < p; }

 private:
  uint64_t state_;
  bool has_spare_normal_ = false;
  double spare_normal_ = 0.0;
};

}  // namespace mvs
