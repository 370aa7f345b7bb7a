#pragma once
// The pipeline's refit and binding of a garment, kept in its cache folder: a
// batch runs one refit and one binding per (body, garment) however many
// motions use them, and a rerun of `tryon animate` into the same folder
// reads them back (docs/pipeline.md).
#include "tryon/bind/garment_binding.h"
#include "tryon/core/mesh.h"
#include "tryon/refit/refit_garment.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace tryon::pipeline::internal {

struct GarmentRefit {
  TriangleMesh garment;  ///< refitted: the input's faces and groups, new positions
  /// The report's "fit" entry (docs/pipeline.md) without its "garment" name.
  nlohmann::json fit;
  std::vector<std::string> worse_than_input;  ///< RefitResult::worse_than_input
  bool from_cache = false;
};

/// The report's fit entry of a refit (without the garment's name).
nlohmann::json fit_entry(const refit::RefitResult& r);

/// refit::refit_garment, or its result read back from `cache_dir`: the file
/// refit-<key>.bin (core/binary_file.h layout, checksummed) keyed by the
/// SHA-256 of the three meshes (positions, faces, groups), every option and
/// a version (bump kRefitCacheVersion when the refit changes what it
/// makes). Computed under a lock of refit-<key>.lock (flock), so processes
/// needing the same refit at once compute it once. The refit is
/// deterministic and positions are stored as raw doubles, so a result read
/// back is the one computed. Not kept with a time budget (options.time_budget_s
/// > 0: the result would depend on the machine) or an empty `cache_dir`.
GarmentRefit refit_with_cache(const TriangleMesh& template_body, const TriangleMesh& body,
                              const TriangleMesh& garment, const refit::RefitOptions& options,
                              const std::filesystem::path& cache_dir);

/// Part of every refit cache key.
constexpr int kRefitCacheVersion = 2;

struct GarmentBind {
  bind::GarmentBinding binding;
  int terms = 0, fell_back_to_nearest = 0;  ///< bind::BindReport's, for the report
  bool from_cache = false;
};

/// bind::bind_garment_to_body, or its result read back from `cache_dir`:
/// bind-<key>.bin (bind/binding_io.h, checksummed) and bind-<key>.json (the
/// report's counts, written last: the entry's file), keyed by the SHA-256 of
/// the body and the garment (positions, faces), every option and a version
/// (kBindCacheVersion). Computed under a lock, as refit_with_cache. An empty
/// `cache_dir`: computed.
GarmentBind bind_with_cache(const TriangleMesh& body, const TriangleMesh& garment, const bind::BindOptions& options,
                            const std::filesystem::path& cache_dir);

/// Part of every binding cache key.
constexpr int kBindCacheVersion = 1;

}  // namespace tryon::pipeline::internal
