// SPDX-License-Identifier: BSD-3-Clause
#include "colmap_plugin/formats/file_lock.h"

#include "colmap_plugin/formats/testing/lock_holder.h"
#include "colmap_plugin/formats/testing/temp_dir.h"

#include <gtest/gtest.h>

namespace mvs {
namespace {

TEST(FileLock, ExcludesOtherHoldersAndIsReleasedWhenDropped) {
  TempDir dir;
  const std::string path = dir / "sub/folder/view.lock";
  {
    FileLock held = FileLock::Acquire(path);
    EXPECT_FALSE(FileLock::TryAcquire(path).has_value());
    FileLock moved = std::move(held);  // the lock moves with the object
    EXPECT_FALSE(FileLock::TryAcquire(path).has_value());
  }
  EXPECT_TRUE(FileLock::TryAcquire(path).has_value());
}

TEST(FileLock, AKilledHolderLeavesNoStaleLock) {
  TempDir dir;
  const std::string path = dir / "workspace.lock";
  LockHoldingChild holder(path);
  EXPECT_FALSE(FileLock::TryAcquire(path).has_value());  // held by another process
  holder.Kill();
  EXPECT_TRUE(FileLock::TryAcquire(path).has_value());
}

TEST(FileLock, AnUncreatableLockFileIsAnErrorNamingIt) {
  TempDir dir;
  WriteFileBytes(dir / "file", "not a folder");
  const std::string error = ErrorOf([&] { FileLock::Acquire(dir / "file/view.lock"); });
  EXPECT_NE(error.find("file/view.lock"), std::string::npos) << error;
}

}  // namespace
}  // namespace mvs
