// SPDX-License-Identifier: BSD-3-Clause
#include "colmap_plugin/formats/file_digest.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>

#include <unistd.h>

namespace mvs {
namespace {

namespace fs = std::filesystem;

fs::path WriteFile(const std::string& name, const std::string& bytes) {
  const fs::path path = fs::temp_directory_path() / ("file_digest_test_" + std::to_string(::getpid()) + name);
  std::ofstream(path, std::ios::binary) << bytes;
  return path;
}

TEST(FileDigest, Sha256MatchesTheStandardDigests) {
  const fs::path abc = WriteFile("abc", "abc");
  EXPECT_EQ(FileSha256(abc.string()), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  // More than one read buffer (64 KiB), so the digest is fed in pieces.
  const fs::path large = WriteFile("large", std::string(1000000, 'a'));
  EXPECT_EQ(FileSha256(large.string()), "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
  fs::remove(abc);
  fs::remove(large);
  EXPECT_EQ(Sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(Sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  try {
    FileSha256("/nonexistent/point_mvsnet.weights");
    FAIL() << "no error";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("/nonexistent/point_mvsnet.weights"), std::string::npos);
  }
}

}  // namespace
}  // namespace mvs
