// SPDX-License-Identifier: BSD-3-Clause
// The weights file without LibTorch: ParseWeightsFile (header, configuration, metadata, tensor table). What
// ReadWeightsFile does with its result (allocate each tensor, copy its bytes) is safe exactly when every record's
// data lie within the file and match its shape, which is checked here.
#include "pointmvsnet/weights_file_format.h"
#include "tests/fuzz/targets/fuzz_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  mvs::fuzz::ParseOrThrowRuntimeError(data, size, [size](const std::string& bytes) {
    const mvs::WeightsFileRecords file = mvs::ParseWeightsFile(bytes, mvs::fuzz::kFuzzSource);
    for (const mvs::WeightsTensorRecord& tensor : file.tensors) {
      if (tensor.data_offset > size || tensor.data_bytes > size - tensor.data_offset) {
        mvs::fuzz::Abort("tensor data outside the file", tensor.name.c_str());
      }
      size_t bytes_of_shape = mvs::WeightsDtypeSize(tensor.dtype);
      bool overflow = false, empty = false;
      for (int64_t d : tensor.shape) {
        if (d < 0) mvs::fuzz::Abort("negative dimension", tensor.name.c_str());
        empty |= d == 0;
        overflow |= __builtin_mul_overflow(bytes_of_shape, static_cast<size_t>(d), &bytes_of_shape);
      }
      if (empty) bytes_of_shape = 0;
      if (overflow && !empty) mvs::fuzz::Abort("tensor size overflows", tensor.name.c_str());
      if (bytes_of_shape != tensor.data_bytes)
        mvs::fuzz::Abort("tensor data size differs from its shape", tensor.name.c_str());
    }
  });
  return 0;
}
