// SPDX-License-Identifier: BSD-3-Clause
// A view's map record (stereo/records/<name>.txt): MapRecord::Parse, and what it parses writes back the same.
#include "colmap_plugin/formats/map_record.h"
#include "tests/fuzz/targets/fuzz_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  mvs::fuzz::ParseOrThrowRuntimeError(data, size, [](const std::string& text) {
    const mvs::MapRecord record = mvs::MapRecord::Parse(text, mvs::fuzz::kFuzzSource);
    const mvs::MapRecord again = mvs::MapRecord::Parse(record.ToText(), mvs::fuzz::kFuzzSource);
    if (again.values != record.values) mvs::fuzz::Abort("a record", "reads back other values than it wrote");
    if (!record.DifferencesTo(again).empty()) mvs::fuzz::Abort("a record", "differs from its own copy");
  });
  return 0;
}
