// SPDX-License-Identifier: BSD-3-Clause
// SHA-256 digests (OpenSSL): of the weights in `--version` and the map records, and of the maps a filter read, so
// that what is up to date is decided by content, not by file times.
#pragma once

#include <string>

namespace mvs {

// SHA-256 of a file's bytes, lower-case hex (comparable with `sha256sum`); throws naming the file when it
// cannot be read.
std::string FileSha256(const std::string& path);
// SHA-256 of `bytes`, lower-case hex.
std::string Sha256Hex(const std::string& bytes);

}  // namespace mvs
