// SPDX-License-Identifier: BSD-3-Clause
// PLY files (fused.ply, meshes) in the three encodings: ParsePly.
#include "colmap_plugin/formats/ply.h"
#include "tests/fuzz/targets/fuzz_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  mvs::fuzz::ParseOrThrowRuntimeError(data, size, [](const std::string& bytes) {
    const mvs::PlyData ply = mvs::ParsePly(bytes, mvs::fuzz::kFuzzSource);
    try {
      ply.Check("parsed");  // what ParsePly promises of its result
    } catch (const std::exception& error) {
      mvs::fuzz::Abort("ParsePly returned data that fails PlyData::Check", error.what());
    }
  });
  return 0;
}
