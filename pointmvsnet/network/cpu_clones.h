// SPDX-License-Identifier: BSD-3-Clause
// The CPU kernels of inference (fused_variance.cc, point_flow.cc) are built once per instruction set and
// the best for the running CPU is chosen at load time (GCC's function multi-versioning): their channel loops
// then vectorise with AVX-512 or AVX2 where the CPU has it, while the binary still runs on any x86-64.
#pragma once

#if defined(__GNUC__) && defined(__x86_64__) && !defined(__clang__)
#define MVS_CPU_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#else
#define MVS_CPU_CLONES
#endif
