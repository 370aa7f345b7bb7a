#include "cached_stages.h"

#include "tryon/bind/binding_io.h"
#include "tryon/core/atomic_file.h"
#include "tryon/core/binary_file.h"
#include "tryon/core/json_file.h"
#include "tryon/core/checksum.h"
#include "tryon/core/errors.h"
#include "tryon/core/shared_cache.h"

#include <type_traits>

namespace tryon::pipeline::internal {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr char kMagic[8] = {'t', 'r', 'y', 'o', 'n', 'r', 'f', 't'};
constexpr std::uint32_t kFormat = 1;

// The bytes a refit depends on, appended to `key`.
template <class T>
void add(std::string& key, const T& value) {
  static_assert(std::is_trivially_copyable_v<T>);
  key.append(reinterpret_cast<const char*>(&value), sizeof value);
}

void add_mesh(std::string& key, const TriangleMesh& m) {
  add(key, m.num_vertices());
  add(key, m.num_faces());
  key.append(reinterpret_cast<const char*>(m.V.data()), sizeof(double) * static_cast<std::size_t>(m.V.size()));
  key.append(reinterpret_cast<const char*>(m.F.data()), sizeof(int) * static_cast<std::size_t>(m.F.size()));
  add(key, m.group_names.size());
  for (const std::string& g : m.group_names) key += g + '\0';
  for (int g : m.face_group) add(key, g);
}

// The size of RefitOptions (x86-64, gcc and clang) when the options below were listed.
constexpr std::size_t kRefitOptionsSize = 152;
// Every option below is part of the key; an option added to RefitOptions
// must be added here (this assertion fails until its size is updated).
static_assert(sizeof(refit::RefitOptions) == kRefitOptionsSize, "a refit option is missing from the refit cache key");

void add_options(std::string& key, const refit::RefitOptions& o) {
  for (const double v : {o.min_clearance, o.target_margin, o.case_two_radius, o.spread_tangential, o.spread_normal,
                         o.smoothing_lambda, o.time_budget_s, o.opening_tolerance, o.binding.min_distance,
                         o.binding.max_distance})
    add(key, v);
  for (const int v : {o.max_iterations, o.rays, o.smoothing_rings, o.smoothing_steps, o.max_self_intersection_rounds,
                      o.untangle_passes, o.global_repair_attempts, o.binding.max_triangles})
    add(key, v);
  for (const bool v : {o.scale_offsets_with_area, o.check_self_intersections}) add(key, v);
  add(key, static_cast<int>(o.binding.spatial.backend));
  add(key, o.binding.spatial.grid_stride);
}

std::string cache_key(const TriangleMesh& template_body, const TriangleMesh& body, const TriangleMesh& garment,
                      const refit::RefitOptions& o) {
  std::string key = "tryon refit cache " + std::to_string(kRefitCacheVersion) + '\0';
  add_mesh(key, template_body);
  add_mesh(key, body);
  add_mesh(key, garment);
  add_options(key, o);
  return sha256_hex(key);
}

GarmentRefit computed(const TriangleMesh& template_body, const TriangleMesh& body, const TriangleMesh& garment,
                      const refit::RefitOptions& options) {
  const refit::RefitResult r = refit::refit_garment(template_body, body, garment, options);
  return {r.garment, fit_entry(r), r.worse_than_input, false};
}

void write_refit(const fs::path& path, const GarmentRefit& g) {
  BinaryFileWriter out(kMagic, kFormat);
  out.put_string(g.fit.dump());
  out.put(static_cast<std::int32_t>(g.garment.num_vertices()));
  for (int v = 0; v < g.garment.num_vertices(); ++v)
    for (int c = 0; c < 3; ++c) out.put(g.garment.V(v, c));
  out.write(path);
}

// The refit kept at `path` of `garment` (whose faces and groups it keeps).
GarmentRefit read_refit(const fs::path& path, const TriangleMesh& garment) {
  BinaryFileReader in(path, kMagic, kFormat, "refit cache");
  GarmentRefit g;
  g.fit = json::parse(in.get_string("fit report"));
  g.worse_than_input = g.fit.at("worse_reasons").get<std::vector<std::string>>();
  if (in.get<std::int32_t>("vertex count") != garment.num_vertices())
    throw InvalidInput(in.name() + ": another vertex count than the garment's");
  g.garment = garment;
  g.garment.N.resize(0, 3);  // as refit_garment returns it: normals recomputed by whoever needs them
  for (int v = 0; v < garment.num_vertices(); ++v)
    for (int c = 0; c < 3; ++c) g.garment.V(v, c) = in.get<double>("positions");
  in.expect_end();
  g.from_cache = true;
  return g;
}

}  // namespace

json fit_entry(const refit::RefitResult& r) {
  double abs_change_median = 0;
  for (const refit::EaseRegionStats& s : r.ease_regions)
    if (s.name == "all") abs_change_median = s.abs_change_median;
  return {{"clean", r.is_clean},
          {"status", verify::to_string(r.verdict.status)},
          {"stop_reason", r.stop_reason},
          {"body_self_intersecting_pairs", r.body_self_intersections},
          {"self_intersections_before", r.self_intersections_before},
          {"self_intersections_after", r.self_intersections_after},
          {"worse_than_input", !r.worse_than_input.empty()},
          {"worse_reasons", r.worse_than_input},
          {"openings_grown_to_clear_skin", r.openings_grown_to_clear_skin},
          {"iterations", r.iterations},
          {"inside_template", r.inside_template},
          {"inside_after_global", r.inside_after_global},
          {"inside_after", r.inside_after},
          {"moved_case_one", r.moved_case_one},
          {"moved_case_two", r.moved_case_two},
          {"moved_by_smoothing", r.moved_by_smoothing},
          {"moved_by_untangling", r.untangling.moved_vertices},
          {"ease_abs_change_median_m", abs_change_median},
          {"min_clearance_m", r.verdict.clearance.is_computed ? json(r.verdict.clearance.min) : json(nullptr)}};
}

GarmentBind bind_with_cache(const TriangleMesh& body, const TriangleMesh& garment, const bind::BindOptions& options,
                            const fs::path& cache_dir) {
  fs::path path;
  if (!cache_dir.empty()) {
    std::string key = "tryon bind cache " + std::to_string(kBindCacheVersion) + '\0';
    add_mesh(key, body);
    add_mesh(key, garment);
    add(key, options.max_triangles);
    add(key, options.min_distance);
    add(key, options.max_distance);
    add(key, static_cast<int>(options.spatial.backend));
    add(key, options.spatial.grid_stride);
    path = cache_dir / ("bind-" + sha256_hex(key) + ".json");
  }
  const auto bin = [](const fs::path& json_path) { return fs::path(json_path).replace_extension(".bin"); };
  return cached_in_file<GarmentBind>(
      path,
      [&](const fs::path& p) {
        GarmentBind g;
        const json counts = read_json_file(p);
        g.terms = counts.at("terms").get<int>();
        g.fell_back_to_nearest = counts.at("fell_back_to_nearest").get<int>();
        g.binding = bind::load_binding(bin(p));
        bind::check_body_matches(g.binding, body, "the binding cache " + p.string());
        if (g.binding.num_garment_vertices() != garment.num_vertices())
          throw InvalidInput(p.string() + ": another garment vertex count");
        g.from_cache = true;
        return g;
      },
      [&] {
        GarmentBind g;
        bind::BindReport report;
        g.binding = bind::bind_garment_to_body(body, garment, options, &report);
        g.terms = report.terms;
        g.fell_back_to_nearest = report.fell_back_to_nearest;
        return g;
      },
      [&](const fs::path& p, const GarmentBind& g) {
        bind::save_binding(bin(p), g.binding);
        write_file_atomically(p, json{{"terms", g.terms}, {"fell_back_to_nearest", g.fell_back_to_nearest}}.dump() + "\n");
      });
}

GarmentRefit refit_with_cache(const TriangleMesh& template_body, const TriangleMesh& body, const TriangleMesh& garment,
                              const refit::RefitOptions& options, const fs::path& cache_dir) {
  const bool keep = !cache_dir.empty() && options.time_budget_s <= 0;
  const fs::path path = keep ? cache_dir / ("refit-" + cache_key(template_body, body, garment, options) + ".bin") : fs::path();
  return cached_in_file<GarmentRefit>(
      path, [&](const fs::path& p) { return read_refit(p, garment); },
      [&] { return computed(template_body, body, garment, options); }, write_refit);
}

}  // namespace tryon::pipeline::internal
