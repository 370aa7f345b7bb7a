#include "tryon/core/atomic_file.h"

#include "tryon/core/errors.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <random>
#include <sstream>

namespace tryon {
namespace fs = std::filesystem;

namespace {

// Unique within the process (counter) and across processes (pid), also
// across machines sharing a folder (a Slurm run folder) or pid namespaces
// with the same pids: a random part.
fs::path temporary_beside(const fs::path& path) {
  static std::atomic<unsigned> counter{0};
  const fs::path folder = path.has_parent_path() ? path.parent_path() : fs::path(".");
  std::ostringstream name;
  name << "." << path.stem().string() << ".tmp-" << ::getpid() << "-" << counter++ << "-" << std::hex
       << std::random_device{}() << path.extension().string();
  return folder / name.str();
}

void check_folder(const fs::path& path) {
  const fs::path folder = path.has_parent_path() ? path.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(folder, ec))
    throw IoError("cannot write " + path.string() + ": folder " + folder.string() + " does not exist");
}

// fsync(2) of a file or folder by name; `what` says which in the message.
void sync_to_disk(const fs::path& target, int flags, const fs::path& path, const char* what) {
  const int fd = ::open(target.c_str(), flags | O_CLOEXEC);
  if (fd < 0) throw IoError("cannot write " + path.string() + ": cannot open " + what + ": " + std::strerror(errno));
  int rc;
  while ((rc = ::fsync(fd)) != 0 && errno == EINTR) {
  }
  const int err = errno;
  ::close(fd);
  // EINVAL: a file system without fsync for folders (some network ones); the
  // rename is then as durable as that file system makes it.
  if (rc != 0 && err != EINVAL) throw IoError("cannot write " + path.string() + ": fsync of " + what + " failed: " + std::strerror(err));
}

// The temporary's bytes reach the disk before the rename, and the rename
// (the folder's entry) after it: a crash of the machine at any moment leaves
// the old file or the complete new one, never an empty or truncated file
// under the final name (rename alone orders nothing on ext4 or XFS).
void rename_into_place(const fs::path& tmp, const fs::path& path) {
  std::error_code ec;
  try {
    sync_to_disk(tmp, O_RDONLY, path, "the temporary file");
  } catch (...) {
    fs::remove(tmp, ec);
    throw;
  }
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw IoError("cannot write " + path.string() + ": rename failed: " + ec.message());
  }
  const fs::path folder = path.has_parent_path() ? path.parent_path() : fs::path(".");
  sync_to_disk(folder, O_RDONLY | O_DIRECTORY, path, "its folder");
}

}  // namespace

void write_file_atomically(const fs::path& path, const std::function<void(std::ostream&)>& write) {
  check_folder(path);
  const fs::path tmp = temporary_beside(path);
  try {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw IoError("cannot write " + path.string() + ": " + std::strerror(errno));
    write(out);
    out.flush();
    if (!out) throw IoError("cannot write " + path.string() + ": write failed (disk full?)");
    out.close();
    if (!out) throw IoError("cannot write " + path.string() + ": close failed");
  } catch (...) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw;
  }
  rename_into_place(tmp, path);
}

void write_file_atomically_by_name(const fs::path& path,
                                   const std::function<void(const fs::path&)>& write) {
  check_folder(path);
  const fs::path tmp = temporary_beside(path);
  try {
    write(tmp);
    std::error_code ec;
    if (!fs::is_regular_file(tmp, ec))
      throw IoError("cannot write " + path.string() + ": the writer produced no file");
  } catch (...) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw;
  }
  rename_into_place(tmp, path);
}

std::string read_file_to_string(const fs::path& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw IoError(path.string() + ": is a folder, not a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError("cannot open " + path.string() + ": " + std::strerror(errno));
  std::string content;
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (size < 0) throw IoError("cannot read " + path.string());
  content.resize(static_cast<std::size_t>(size));
  in.seekg(0, std::ios::beg);
  in.read(content.data(), size);
  if (!in) throw IoError("cannot read " + path.string() + ": read failed");
  return content;
}

void write_file_atomically(const std::filesystem::path& path, const std::string& content) {
  write_file_atomically(path, [&](std::ostream& out) { out.write(content.data(), static_cast<std::streamsize>(content.size())); });
}

}  // namespace tryon
