#pragma once
// The skin weights file (`weights.bin` of a rig folder). Little-endian binary:
//   "TRYONSKW", format version (u32),
//   body: vertex count, face count (i32), topology and position checksums (u64),
//   joint count (i32), then each joint name (u32 length, bytes),
//   k (i32), joints (i32, #V*k, row by row), weights (f64, #V*k),
//   fallback vertex count (i32) and indices (i32),
//   FNV-1a checksum (u64) of every byte before it.
#include "tryon/rig/skin_weights.h"

#include <filesystem>

namespace tryon::rig {

/// Written atomically (core/atomic_file.h). @pre check_skin_weights(weights) passes. Throws IoError.
void save_skin_weights(const std::filesystem::path& path, const SkinWeights& weights);

/// Throws IoError (unreadable) or InvalidInput naming the file (not a weights
/// file, another version, truncated, checksum mismatch, inconsistent content).
SkinWeights load_skin_weights(const std::filesystem::path& path);
/// The same from the file's bytes (`name` in messages).
SkinWeights parse_skin_weights(std::string bytes, const std::string& name);

}  // namespace tryon::rig
