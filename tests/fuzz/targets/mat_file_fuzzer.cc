// SPDX-License-Identifier: BSD-3-Clause
// COLMAP matrix files (depth, normal, confidence maps): ParseMatFile.
#include "colmap_plugin/formats/mat_file.h"
#include "tests/fuzz/targets/fuzz_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  mvs::fuzz::ParseOrThrowRuntimeError(data, size, [](const std::string& bytes) {
    const mvs::MatFile mat = mvs::ParseMatFile(bytes, mvs::fuzz::kFuzzSource);
    if (mat.data().size() != static_cast<size_t>(mat.width()) * mat.height() * mat.channels()) {
      mvs::fuzz::Abort("inconsistent matrix", "data size differs from width x height x channels");
    }
  });
  return 0;
}
