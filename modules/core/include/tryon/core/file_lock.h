#pragma once
// An exclusive lock on a file shared by processes (flock(2); on NFS Linux
// maps it to a byte-range lock), held while the object lives: the batch
// engine's job locks, and the caches that processes share (a template, a
// refit), built by one of them while the others wait.
#include <filesystem>
#include <memory>

namespace tryon {

class FileLock {
 public:
  /// Creates `path` if missing and blocks until the lock is held. Throws
  /// IoError naming the file.
  explicit FileLock(const std::filesystem::path& path);
  /// The lock if it is free now, else null (it is held elsewhere).
  static std::unique_ptr<FileLock> try_lock(const std::filesystem::path& path);
  ~FileLock();
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;

 private:
  explicit FileLock(int fd) : fd_(fd) {}
  int fd_ = -1;
};

}  // namespace tryon
