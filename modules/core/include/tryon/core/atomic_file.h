#pragma once
// Nothing is written half-way: every output goes to a temporary file in the
// destination's folder (same file system, so rename is atomic) and is renamed
// over the destination only once complete. A failure removes the temporary.
// The temporary is fsync'ed before the rename and its folder after it, so a
// crash of the machine (not only of the process) never leaves a truncated or
// empty file under the final name (about 0.5 ms per file on this machine).
#include <filesystem>
#include <functional>
#include <iosfwd>
#include <string>

namespace tryon {

/// Writes `path` through `write(stream)`; the stream is binary. Throws IoError
/// (naming the path) if the folder is missing, the stream fails or the rename
/// fails; rethrows whatever `write` throws. Either the complete new file is at
/// `path` afterwards, or the previous content (if any) is untouched.
void write_file_atomically(const std::filesystem::path& path,
                           const std::function<void(std::ostream&)>& write);

/// Writes `content` (bytes, as they are) to `path` the same way.
void write_file_atomically(const std::filesystem::path& path, const std::string& content);

/// For writers that need a file name (OpenMesh chooses the format from the
/// extension): `write(temporary)` must create the file `temporary`, which has
/// the same extension as `path`; it is then renamed to `path`.
void write_file_atomically_by_name(const std::filesystem::path& path,
                                   const std::function<void(const std::filesystem::path&)>& write);

/// The whole content of a file. Throws IoError naming the path.
std::string read_file_to_string(const std::filesystem::path& path);

}  // namespace tryon
