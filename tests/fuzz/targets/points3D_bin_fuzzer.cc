// SPDX-License-Identifier: BSD-3-Clause
// COLMAP sparse model points3D.bin: ParsePoints3DBinary.
#include "colmap_plugin/formats/sparse_model.h"
#include "tests/fuzz/targets/fuzz_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  mvs::fuzz::ParseOrThrowRuntimeError(
      data, size, [](const std::string& bytes) { mvs::ParsePoints3DBinary(bytes, mvs::fuzz::kFuzzSource); });
  return 0;
}
