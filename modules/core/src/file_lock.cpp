#include "tryon/core/file_lock.h"

#include "tryon/core/errors.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace tryon {

namespace {

// The open, locked descriptor; -1 when `wait` is false and the lock is held elsewhere.
int open_and_lock(const std::filesystem::path& path, bool wait) {
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) throw IoError("cannot open " + path.string() + ": " + std::strerror(errno));
  while (::flock(fd, LOCK_EX | (wait ? 0 : LOCK_NB)) != 0) {
    if (errno == EINTR) continue;
    const int err = errno;
    ::close(fd);
    if (err == EWOULDBLOCK) return -1;
    throw IoError("cannot lock " + path.string() + ": " + std::strerror(err));
  }
  return fd;
}

}  // namespace

FileLock::FileLock(const std::filesystem::path& path) : fd_(open_and_lock(path, true)) {}

std::unique_ptr<FileLock> FileLock::try_lock(const std::filesystem::path& path) {
  const int fd = open_and_lock(path, false);
  if (fd < 0) return nullptr;
  try {
    return std::unique_ptr<FileLock>(new FileLock(fd));
  } catch (...) {
    ::close(fd);
    throw;
  }
}

FileLock::~FileLock() {
  if (fd_ >= 0) ::close(fd_);  // closing releases the lock
}

}  // namespace tryon
