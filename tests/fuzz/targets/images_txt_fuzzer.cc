// SPDX-License-Identifier: BSD-3-Clause
// COLMAP sparse model images.txt: ParseImagesText.
#include "colmap_plugin/formats/sparse_model.h"
#include "tests/fuzz/targets/fuzz_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  mvs::fuzz::ParseOrThrowRuntimeError(data, size, [](const std::string& text) {
    for (const auto& [id, image] : mvs::ParseImagesText(text, mvs::fuzz::kFuzzSource)) {
      if (image.points2D.size() != image.point3D_ids.size()) {
        mvs::fuzz::Abort("inconsistent image", "points2D and point3D_ids differ in length");
      }
      if (image.name.empty()) mvs::fuzz::Abort("inconsistent image", "empty name");
    }
  });
  return 0;
}
