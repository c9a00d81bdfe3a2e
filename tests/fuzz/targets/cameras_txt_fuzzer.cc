// SPDX-License-Identifier: BSD-3-Clause
// COLMAP sparse model cameras.txt: ParseCamerasText.
#include "colmap_plugin/formats/sparse_model.h"
#include "tests/fuzz/targets/fuzz_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  mvs::fuzz::ParseOrThrowRuntimeError(data, size, [](const std::string& text) {
    for (const auto& [id, camera] : mvs::ParseCamerasText(text, mvs::fuzz::kFuzzSource)) {
      if (static_cast<int>(camera.params.size()) != mvs::CameraModelNumParams(camera.model)) {
        mvs::fuzz::Abort("inconsistent camera", "parameter count differs from the model's");
      }
    }
  });
  return 0;
}
