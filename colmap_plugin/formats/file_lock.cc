// SPDX-License-Identifier: BSD-3-Clause
#include "colmap_plugin/formats/file_lock.h"

#include <fcntl.h>
#include <unistd.h>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <utility>

namespace mvs {

std::optional<FileLock> FileLock::Lock(const std::string& path, bool wait) {
  const std::filesystem::path file(path);
  std::error_code error;
  if (file.has_parent_path()) std::filesystem::create_directories(file.parent_path(), error);
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
  if (fd < 0) throw std::runtime_error(path + ": cannot create the lock file (" + std::strerror(errno) + ")");
  struct flock lock {};
  lock.l_type = F_WRLCK;
  lock.l_whence = SEEK_SET;  // l_start = l_len = 0: the whole file
  while (::fcntl(fd, wait ? F_OFD_SETLKW : F_OFD_SETLK, &lock) != 0) {
    if (errno == EINTR) continue;
    const int lock_error = errno;
    ::close(fd);
    if (!wait && (lock_error == EAGAIN || lock_error == EACCES)) return std::nullopt;
    throw std::runtime_error(path + ": cannot lock (" + std::strerror(lock_error) + ")");
  }
  return FileLock(path, fd);
}

FileLock FileLock::Acquire(const std::string& path) { return *Lock(path, true); }

std::optional<FileLock> FileLock::TryAcquire(const std::string& path) { return Lock(path, false); }

FileLock::FileLock(FileLock&& other) noexcept : path_(std::move(other.path_)), fd_(std::exchange(other.fd_, -1)) {}

FileLock& FileLock::operator=(FileLock&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    path_ = std::move(other.path_);
    fd_ = std::exchange(other.fd_, -1);
  }
  return *this;
}

FileLock::~FileLock() {
  if (fd_ >= 0) ::close(fd_);  // closing the description releases its lock
}

}  // namespace mvs
