#pragma once
// A value kept in a file that processes share (a batch run's cache: the
// generated templates, rigs, refits), built by one of them while the others
// wait. The file's name is its key: it must say everything the value
// depends on. The cache only saves time: whatever goes wrong with it (a
// damaged file, a folder that cannot be created or locked, a full disk), the
// value is made here, the same as it would be read.
#include "tryon/core/errors.h"
#include "tryon/core/file_lock.h"

#include <filesystem>
#include <functional>
#include <memory>
#include <optional>

namespace tryon {

/// `read(path)` when the file is there and reads (throwing means it does
/// not); otherwise, under an exclusive lock of `path` + ".lock" (FileLock),
/// `read` again (another process may have made it meanwhile), else `make()`
/// and `write(path, value)` (atomically: write_file_atomically). A file that
/// does not read is made again and replaced. An empty `path`: make() alone.
template <class T>
T cached_in_file(const std::filesystem::path& path, const std::function<T(const std::filesystem::path&)>& read,
                 const std::function<T()>& make,
                 const std::function<void(const std::filesystem::path&, const T&)>& write) {
  if (path.empty()) return make();
  std::error_code ec;
  const auto try_read = [&]() -> std::optional<T> {
    if (!std::filesystem::exists(path, ec)) return std::nullopt;
    try {
      return read(path);
    } catch (const std::exception&) {
      return std::nullopt;  // damaged (a crash of an older writer, a disk error): made again
    }
  };
  // Files are written atomically and checksummed: read without the lock first.
  if (std::optional<T> v = try_read()) return std::move(*v);
  std::unique_ptr<FileLock> lock;
  try {
    std::filesystem::create_directories(path.parent_path());
    lock = std::make_unique<FileLock>(path.string() + ".lock");
  } catch (const std::exception&) {
    return make();  // no cache here (read-only, no locks on this file system): made without it
  }
  if (std::optional<T> v = try_read()) return std::move(*v);
  T value = make();
  try {
    write(path, value);
  } catch (const IoError&) {
    // Not kept (a full disk): the next process makes it again.
  }
  return value;
}

}  // namespace tryon
