#include "tryon/io/mhclo.h"

#include "tryon/core/atomic_file.h"
#include "tryon/core/checksum.h"
#include "tryon/core/errors.h"

#include "text_scan.h"

#include <cstdio>

#include <cmath>
#include <sstream>

namespace tryon::io {

namespace {

// A base-vertex index as read (a double, so 1.1e46 or 99999999999 is
// range-checked before any cast).
template <class Fail>
int vertex_index(double v, const Fail& fail) {
  if (!(v >= 0) || v != std::floor(v) || v > 2147483647.0) {
    char text[40];
    std::snprintf(text, sizeof text, "%.17g", v);
    fail(std::string("vertex index ") + text + " is not an integer in [0, 2147483647]");
  }
  return static_cast<int>(v);
}

// MakeHuman's base mesh has 19,158 vertices; a list of millions is damage.
constexpr std::size_t kMaxDeleteVerts = std::size_t{1} << 24;

}  // namespace

MhcloFitting read_mhclo(const std::filesystem::path& path) {
  return parse_mhclo(read_file_to_string(path), path.string());
}

MhcloFitting parse_mhclo(std::string_view text, const std::string& name) {
  MhcloFitting fit;
  fit.source = name;
  std::istringstream in{std::string(text)};
  std::string line;
  int line_number = 0;
  enum class Section { Header, Verts, Delete } section = Section::Header;
  auto fail = [&](const std::string& what) { throw InvalidInput(name + ":" + std::to_string(line_number) + ": " + what); };
  while (std::getline(in, line)) {
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    std::istringstream tokens(line);
    std::string first;
    tokens >> first;
    if (first.empty()) continue;
    if (first == "verts") {
      section = Section::Verts;
      continue;
    }
    if (first == "delete_verts") {
      section = Section::Delete;
      continue;
    }
    double first_value = 0;
    const bool numeric = internal::parse_number(first, first_value);  // also "nan" and "inf", refused below
    if (section == Section::Verts && numeric) {
      std::vector<double> values;
      std::string_view rest = line;
      for (std::string_view t = internal::next_token(rest); !t.empty(); t = internal::next_token(rest)) {
        double v = 0;
        if (!internal::parse_number(t, v)) fail("malformed number " + internal::quoted(t) + " in a verts row");
        if (!std::isfinite(v)) fail("the verts row holds the non-finite number " + internal::quoted(t));
        values.push_back(v);
      }
      MhcloFitting::Row row;
      row.line = line_number;
      if (values.size() != 1 && values.size() != 9)
        fail("a verts row needs 1 or 9 numbers, found " + std::to_string(values.size()));
      for (std::size_t k = 0; k < 3 && k < values.size(); ++k) row.vertex[k] = vertex_index(values[k], fail);
      if (values.size() == 9)
        for (int k = 0; k < 3; ++k) {
          row.weight[k] = values[3 + k];
          row.offset(k) = values[6 + k];
        }
      fit.rows.push_back(row);
      continue;
    }
    if (section == Section::Delete && numeric) {
      // Indices and ranges "a - b" (inclusive), as MakeHuman writes them.
      std::string_view rest = line;
      bool range = false;
      for (std::string_view t = internal::next_token(rest); !t.empty(); t = internal::next_token(rest)) {
        if (t == "-") {
          if (range || fit.delete_verts.empty()) fail("a '-' in delete_verts without a first index");
          range = true;
          continue;
        }
        double v = 0;
        if (!internal::parse_number(t, v)) fail("malformed number " + internal::quoted(t) + " in delete_verts");
        const int last = vertex_index(v, fail);
        if (!range) {
          fit.delete_verts.push_back(last);
          continue;
        }
        const int first = fit.delete_verts.back();
        if (last < first) fail("delete_verts range " + std::to_string(first) + " - " + std::to_string(last) + " is backwards");
        if (fit.delete_verts.size() + static_cast<std::size_t>(last - first) > kMaxDeleteVerts)
          fail("delete_verts lists more than " + std::to_string(kMaxDeleteVerts) + " vertices");
        for (long long k = first + 1LL; k <= last; ++k) fit.delete_verts.push_back(static_cast<int>(k));
        range = false;
      }
      if (range) fail("a delete_verts range without its last index");
      continue;
    }
    section = Section::Header;  // any keyword ends a numeric section
    if (first == "name") tokens >> fit.name;
    else if (first == "basemesh") tokens >> fit.basemesh;
    else if (first == "obj_file") tokens >> fit.obj_file;
    else if (first == "x_scale" || first == "y_scale" || first == "z_scale") {
      MhcloFitting::AxisScale& s = fit.scale[first[0] - 'x'];
      double i = 0, j = 0;
      if (!(tokens >> i >> j >> s.reference)) fail("expected '" + first + " i j reference'");
      s.i = vertex_index(i, fail);
      s.j = vertex_index(j, fail);
      if (!(s.reference > 0) || !std::isfinite(s.reference)) fail(first + " reference distance must be finite and > 0");
      s.is_given = true;
      s.line = line_number;
    }
  }
  if (fit.rows.empty()) throw InvalidInput(name + ": no verts section (not an .mhclo file?)");
  return fit;
}

namespace {

// What we know of the base meshes .mhclo files name.
struct KnownBasemesh {
  int vertices = 0;                 ///< 0: not known
  std::uint64_t face_fingerprint = 0;  ///< face_set_fingerprint as io::read_mesh reads it (all groups)
};

KnownBasemesh known_basemesh(const std::string& basemesh) {
  if (basemesh == "hm08") return {19158, 0xde64e34e63da7029ull};
  return {};
}

}  // namespace

int known_basemesh_vertices(const std::string& basemesh) { return known_basemesh(basemesh).vertices; }

void check_mhclo_base(const MhcloFitting& fit, int base_vertices, const std::string& base_name) {
  const int expected = known_basemesh_vertices(fit.basemesh);
  if (expected > 0 && base_vertices != expected)
    throw InvalidInput(fit.source + " was made for MakeHuman's base mesh " + fit.basemesh + " (" +
                       std::to_string(expected) + " vertices, helpers included), but " + base_name + " has " +
                       std::to_string(base_vertices) +
                       " vertices: give base.obj or a reshaped copy of it (tryon reshape --base-out), not a proxy "
                       "mesh or its body group alone");
}

void check_mhclo_base(const MhcloFitting& fit, const TriangleMesh& base, const std::string& base_name) {
  check_mhclo_base(fit, base.num_vertices(), base_name);
  const std::uint64_t expected = known_basemesh(fit.basemesh).face_fingerprint;
  if (expected == 0) return;
  const std::uint64_t found = face_set_fingerprint(base.F);
  if (found != expected)
    throw InvalidInput(fit.source + " was made for MakeHuman's base mesh " + fit.basemesh + ", but " + base_name +
                       ", with its vertex count, has other faces (face fingerprint " + to_hex(found) + ", " +
                       fit.basemesh + "'s is " + to_hex(expected) + "): it is another mesh, or a copy whose faces "
                       "were changed; give base.obj or a reshaped copy of it (tryon reshape --base-out)");
}

MatrixX3dR place_mhclo_garment(const MhcloFitting& fit, const MatrixX3dR& V_base) {
  const int nb = static_cast<int>(V_base.rows());
  check_mhclo_base(fit, nb, "the base mesh");
  auto check = [&](int v, int line, const std::string& what) {
    if (v < 0 || v >= nb)
      throw InvalidInput(fit.source + ":" + std::to_string(line) + ": " + what + " uses base vertex " +
                         std::to_string(v) + ", but the base mesh has " + std::to_string(nb) +
                         " vertices (is it MakeHuman's base mesh?)");
  };
  Eigen::Vector3d s = Eigen::Vector3d::Ones();
  for (int axis = 0; axis < 3; ++axis) {
    const MhcloFitting::AxisScale& a = fit.scale[axis];
    if (!a.is_given) continue;
    check(a.i, a.line, "the scale line");
    check(a.j, a.line, "the scale line");
    s(axis) = std::abs(V_base(a.i, axis) - V_base(a.j, axis)) / a.reference;
  }
  MatrixX3dR V(static_cast<int>(fit.rows.size()), 3);
  for (std::size_t k = 0; k < fit.rows.size(); ++k) {
    const MhcloFitting::Row& r = fit.rows[k];
    Eigen::RowVector3d p = Eigen::RowVector3d::Zero();
    for (int c = 0; c < 3; ++c) {
      if (r.weight[c] == 0) continue;
      check(r.vertex[c], r.line, "verts row " + std::to_string(k));
      p += r.weight[c] * V_base.row(r.vertex[c]);
    }
    p += r.offset.cwiseProduct(s).transpose();
    V.row(static_cast<int>(k)) = p;
  }
  return V;
}

}  // namespace tryon::io
