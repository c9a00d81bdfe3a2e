// SPDX-License-Identifier: BSD-3-Clause
// Advisory locks on files, for runs that share one workspace folder (shards of a cluster job, a resubmitted
// task while the old one still runs). Open-file-description fcntl locks: NFS carries them to the server, and
// the kernel releases them when the holder ends, however it ends, so a killed run leaves no stale lock.
#pragma once

#include <optional>
#include <string>

namespace mvs {

class FileLock {
 public:
  // Waits until the lock on `path` (created with its folders when missing) is held. Throws naming the path
  // when the file cannot be created or locked.
  static FileLock Acquire(const std::string& path);
  // The lock when no other holder has it, else nothing.
  static std::optional<FileLock> TryAcquire(const std::string& path);

  FileLock(FileLock&& other) noexcept;
  FileLock& operator=(FileLock&& other) noexcept;
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;
  ~FileLock();

  const std::string& path() const { return path_; }

 private:
  FileLock(std::string path, int fd) : path_(std::move(path)), fd_(fd) {}
  static std::optional<FileLock> Lock(const std::string& path, bool wait);

  std::string path_;
  int fd_ = -1;
};

}  // namespace mvs
