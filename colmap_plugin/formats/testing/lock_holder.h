// SPDX-License-Identifier: BSD-3-Clause
// Test helper: another process that holds a file lock, as a concurrent run (or one killed while it holds the
// lock) would. The constructor returns once the child holds the lock; Kill() ends it as SIGKILL would.
#pragma once

#include "colmap_plugin/formats/file_lock.h"

#include <sys/wait.h>
#include <unistd.h>
#include <csignal>
#include <stdexcept>
#include <string>

namespace mvs {

class LockHoldingChild {
 public:
  explicit LockHoldingChild(const std::string& path) {
    int ready[2];
    if (pipe(ready) != 0) throw std::runtime_error("LockHoldingChild: pipe failed");
    pid_ = fork();
    if (pid_ < 0) throw std::runtime_error("LockHoldingChild: fork failed");
    if (pid_ == 0) {
      FileLock lock = FileLock::Acquire(path);
      const char byte = 1;
      if (write(ready[1], &byte, 1) != 1) _exit(1);
      pause();
      _exit(0);
    }
    char byte = 0;
    const bool held = read(ready[0], &byte, 1) == 1;
    close(ready[0]);
    close(ready[1]);
    if (!held) {
      Kill();
      throw std::runtime_error("LockHoldingChild: the child could not lock " + path);
    }
  }
  ~LockHoldingChild() { Kill(); }
  LockHoldingChild(const LockHoldingChild&) = delete;
  LockHoldingChild& operator=(const LockHoldingChild&) = delete;

  void Kill() {
    if (pid_ <= 0) return;
    kill(pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
    pid_ = -1;
  }

 private:
  pid_t pid_ = -1;
};

}  // namespace mvs
