// SPDX-License-Identifier: BSD-3-Clause
// COLMAP's stereo/patch-match.cfg: ParsePatchMatchConfig.
#include "colmap_plugin/formats/workspace.h"
#include "tests/fuzz/targets/fuzz_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  mvs::fuzz::ParseOrThrowRuntimeError(data, size, [](const std::string& text) {
    for (const mvs::PatchMatchEntry& entry : mvs::ParsePatchMatchConfig(text, mvs::fuzz::kFuzzSource)) {
      if (entry.reference.empty()) mvs::fuzz::Abort("an entry", "without a reference image");
      if (entry.kind == mvs::PatchMatchEntry::Kind::kAuto && entry.auto_count <= 0) {
        mvs::fuzz::Abort("an __auto__ entry", "without a positive count");
      }
      if (entry.kind == mvs::PatchMatchEntry::Kind::kExplicit && entry.source_names.empty()) {
        mvs::fuzz::Abort("an explicit entry", "without sources");
      }
    }
  });
  return 0;
}
