// SPDX-License-Identifier: BSD-3-Clause
// The contract every fuzzed reader keeps: any input either parses or throws std::runtime_error whose message
// names the file (here `kFuzzSource`). Anything else (another exception type, a message without the file name)
// aborts, which libFuzzer reports as a crash; memory errors, undefined behaviour, leaks, huge allocations and
// hangs are reported by the sanitizers and libFuzzer themselves.
#pragma once

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <stdexcept>
#include <string>

namespace mvs::fuzz {

inline const std::string kFuzzSource = "fuzz-input";

[[noreturn]] inline void Abort(const char* what, const char* message) {
  std::fprintf(stderr, "fuzz contract broken: %s: %s\n", what, message);
  std::abort();
}

// Calls `parse(bytes)` and checks the contract; returns whether it parsed.
template <typename Parse>
bool ParseOrThrowRuntimeError(const uint8_t* data, size_t size, Parse parse) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  try {
    parse(bytes);
    return true;
  } catch (const std::runtime_error& error) {
    if (std::string(error.what()).find(kFuzzSource) == std::string::npos) {
      Abort("std::runtime_error without the file name", error.what());
    }
  } catch (const std::exception& error) {
    Abort("an exception other than std::runtime_error", error.what());
  }
  return false;
}

}  // namespace mvs::fuzz
