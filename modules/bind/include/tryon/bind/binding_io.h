#pragma once
// The binding file: so that `tryon bind` and `tryon deform` are separate steps.
// Little-endian binary: "TRYONBND", format version (u32), options (m: i32,
// min, max: f64, backend: i32), body vertex and face counts (i32), the two
// body checksums (u64), garment vertex and face counts (i32), garment faces
// (i32 x 3 each), offsets (i32, #garment vertices + 1), terms (face: i32,
// l1 l2 l3 d A0 w: f64 each), and an FNV-1a checksum (u64) of everything
// before it.
#include "tryon/bind/garment_binding.h"

#include <filesystem>

namespace tryon::bind {

/// Written atomically. Throws IoError.
void save_binding(const std::filesystem::path& path, const GarmentBinding& binding);

/// Throws IoError (unreadable) or InvalidInput (not a binding file, another
/// version, truncated, corrupt checksum, inconsistent counts).
GarmentBinding load_binding(const std::filesystem::path& path);
/// The same from the file's bytes (`name` in messages).
GarmentBinding parse_binding(std::string bytes, const std::string& name);

/// Throws InvalidInput, naming both counts, when `body` (a deformed frame)
/// does not have the bound body's vertex count and faces.
void check_body_matches(const GarmentBinding& binding, const TriangleMesh& body, const std::string& body_name);

}  // namespace tryon::bind
