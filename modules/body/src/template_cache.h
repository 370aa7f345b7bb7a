#pragma once
// Generated templates kept in a folder that processes share
// (MannequinOptions::template_cache, GarmentOptions::template_cache): the
// batch workers and Slurm tasks of one run build each template once instead
// of once per process (docs/batch.md, "Templates built once").
#include "tryon/core/mesh.h"

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace tryon::body::internal {

/// Part of every cached file's name: bump it whenever a template generator
/// changes what it makes, so that no folder serves a template of an older one.
constexpr int kTemplateGeneratorVersion = 1;

/// The `expected_meshes` meshes `build()` makes, kept as `folder/name`
/// (core/shared_cache.h; core/binary_file.h layout: magic, version, raw
/// little-endian doubles and indices, checksum). The file is read when it is
/// there and sound; otherwise `build()` runs under an exclusive lock of
/// `folder/name.lock` (flock: a process that needs the same file meanwhile
/// waits, then reads it) and the file is written atomically. A file that
/// does not read (another version, a checksum mismatch, indices out of
/// range, another number of meshes) is built again and replaced; a folder
/// that cannot be used means build() alone. Positions round-trip bit for
/// bit, so a template read back gives the same results as one just built.
/// An empty `folder`: build() alone.
std::vector<TriangleMesh> cached_template_meshes(const std::filesystem::path& folder, const std::string& name,
                                                 std::size_t expected_meshes,
                                                 const std::function<std::vector<TriangleMesh>()>& build);

}  // namespace tryon::body::internal
