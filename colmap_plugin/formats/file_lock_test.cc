#include "colmap_plugin/formats/file_lock.h"

#include "colmap_plugin/formats/testing/temp_dir.h"

#include <gtest/gtest.h>

#include <csignal>
#include <sys/wait.h>
#include <unistd.h>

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
  int ready[2];
  ASSERT_EQ(pipe(ready), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    FileLock lock = FileLock::Acquire(path);
    const char byte = 1;
    if (write(ready[1], &byte, 1) != 1) _exit(1);
    pause();
    _exit(0);
  }
  char byte = 0;
  ASSERT_EQ(read(ready[0], &byte, 1), 1);
  EXPECT_FALSE(FileLock::TryAcquire(path).has_value());  // held by another process
  kill(child, SIGKILL);
  waitpid(child, nullptr, 0);
  EXPECT_TRUE(FileLock::TryAcquire(path).has_value());
  close(ready[0]);
  close(ready[1]);
}

TEST(FileLock, AnUncreatableLockFileIsAnErrorNamingIt) {
  TempDir dir;
  WriteFileBytes(dir / "file", "not a folder");
  const std::string error = ErrorOf([&] { FileLock::Acquire(dir / "file/view.lock"); });
  EXPECT_NE(error.find("file/view.lock"), std::string::npos) << error;
}

}  // namespace
}  // namespace mvs
