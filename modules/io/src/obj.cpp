#include "tryon/io/obj.h"

#include "tryon/core/atomic_file.h"
#include "tryon/core/errors.h"
#include "tryon/io/mtl.h"

#include "resolve_path.h"
#include "text_scan.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <ostream>
#include <sstream>
#include <unordered_map>
#include <unordered_set>

namespace tryon::io {

namespace {

using internal::next_token;
using internal::quoted;
using internal::trim;

// Statements we accept and ignore: parameter-space vertices, lines and
// points, and the free-form geometry statements of the OBJ specification.
const std::unordered_set<std::string_view>& ignored_statements() {
  static const std::unordered_set<std::string_view> set = {
      "vp",   "l",        "p",
      "cstype", "deg",   "bmat", "step",  "curv",  "curv2",  "surf",     "parm",     "trim",
      "hole", "scrv",    "sp",   "end",   "con",   "mg",     "bevel",    "c_interp", "d_interp",
      "lod",  "shadow_obj", "trace_obj", "ctech", "stech", "maplib", "usemap"};
  return set;
}

class ObjParser {
 public:
  ObjParser(std::string_view text, const std::string& name) : text_(text), name_(name) {}

  [[noreturn]] void fail(const std::string& what) const {
    throw InvalidInput(name_ + ":" + std::to_string(line_number_) + ": " + what);
  }

  double parse_coordinate(std::string_view token, const char* axis) const {
    if (token.empty()) fail(std::string("vertex has no ") + axis + " coordinate (needs x y z)");
    double value = 0;
    if (!internal::parse_number(token, value))
      fail(std::string("vertex ") + axis + " coordinate " + quoted(token) + " is not a number");
    if (!std::isfinite(value))
      fail(std::string("vertex ") + axis + " coordinate " + quoted(token) + " is not finite");
    return value;
  }

  // A 1-based or negative (relative) OBJ index into a list of `count`
  // entries, 0-based; `what` names the list in messages ("vertex").
  int resolve_index(long long index, long long count, int polygon_corner, const char* what,
                    const char* plural) const {
    const std::string corner = "face corner " + std::to_string(polygon_corner + 1);
    if (index == 0) fail(corner + " uses " + what + " index 0 (OBJ indices start at 1)");
    const long long resolved = index > 0 ? index - 1 : count + index;
    if (resolved < 0 || resolved >= count)
      fail(corner + " uses " + (index < 0 ? "relative " : "") + what + " " + std::to_string(index) + ", but only " +
           std::to_string(count) + " " + plural + " are defined before this line");
    return static_cast<int>(resolved);
  }

  struct Corner {
    int vertex = -1, uv = -1, normal = -1;
  };

  // One face corner "v", "v/vt", "v//vn" or "v/vt/vn", 0-based (-1: none).
  Corner parse_corner(std::string_view token, int polygon_corner) const {
    std::string_view parts[3];
    int count = 0;
    for (std::string_view rest = token;; ++count) {
      if (count == 3) fail("face corner " + quoted(token) + " has too many '/' parts");
      const std::size_t slash = rest.find('/');
      parts[count] = rest.substr(0, slash);
      if (slash == std::string_view::npos) break;
      rest = rest.substr(slash + 1);
    }
    long long index[3] = {0, 0, 0};
    for (int i = 0; i <= count; ++i) {
      const std::string_view t = parts[i];
      if (t.empty() && i > 0) continue;  // v//vn, or a trailing slash
      const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), index[i]);
      if (t.empty() || ec != std::errc() || end != t.data() + t.size())
        fail(i == 0 ? "face corner " + std::to_string(polygon_corner + 1) + " " + quoted(token) +
                          " is not a vertex index"
                    : "face corner " + quoted(token) + " has a malformed texture/normal index");
    }
    Corner c;
    c.vertex = resolve_index(index[0], static_cast<long long>(x_.size() / 3), polygon_corner, "vertex", "vertices");
    if (index[1] != 0)
      c.uv = resolve_index(index[1], static_cast<long long>(uv_.size() / 2), polygon_corner, "texture coordinate",
                            "texture coordinates");
    if (index[2] != 0) c.normal = resolve_index(index[2], normal_slots_, polygon_corner, "normal", "normals");
    if (count >= 1 && !parts[1].empty() && index[1] == 0)
      fail("face corner " + quoted(token) + " uses texture coordinate index 0 (OBJ indices start at 1)");
    if (count >= 2 && !parts[2].empty() && index[2] == 0)
      fail("face corner " + quoted(token) + " uses normal index 0 (OBJ indices start at 1)");
    return c;
  }

  // The index of `name` in `label`'s table, added on first use.
  static int label_index(PolygonLabel& label, std::string_view name) {
    const auto it = std::find(label.names.begin(), label.names.end(), name);
    if (it != label.names.end()) return static_cast<int>(it - label.names.begin());
    label.names.emplace_back(name);
    return static_cast<int>(label.names.size()) - 1;
  }

  // A `vt` or `vn` line: up to `max_numbers` finite numbers, at least `min_numbers`.
  void parse_numbers(std::string_view rest, int min_numbers, int max_numbers, const char* what, double* out) {
    int n = 0;
    for (std::string_view t = next_token(rest); !t.empty(); t = next_token(rest), ++n) {
      if (n == max_numbers) fail(std::string(what) + " has more than " + std::to_string(max_numbers) + " numbers");
      double value = 0;
      if (!internal::parse_number(t, value)) fail(std::string(what) + " " + quoted(t) + " is not a number");
      if (!std::isfinite(value)) fail(std::string(what) + " " + quoted(t) + " is not finite");
      if (n < 2) out[n] = value;
    }
    if (n < min_numbers)
      fail(std::string(what) + " has " + std::to_string(n) + " numbers, needs at least " + std::to_string(min_numbers));
  }

  int group_index(std::string_view name) {
    const std::string key(name.empty() ? std::string_view("default") : name);
    const auto it = group_lookup_.find(key);
    if (it != group_lookup_.end()) return it->second;
    const int id = static_cast<int>(group_names_.size());
    group_lookup_.emplace(key, id);
    group_names_.push_back(key);
    group_polygons_.push_back(0);
    return id;
  }

  TriangleMesh parse(const MeshReadOptions& options, MeshReadInfo* info) {
    if (text_.empty()) throw InvalidInput(name_ + ": file is empty");
    const std::size_t nul = text_.find('\0');
    if (nul != std::string_view::npos) {
      line_number_ = 1 + static_cast<int>(std::count(text_.begin(), text_.begin() + nul, '\n'));
      fail("binary data (NUL byte): not an OBJ text file");
    }
    // A rough capacity guess keeps reallocation out of the hot loop.
    x_.reserve(text_.size() / 40);
    corners_.reserve(text_.size() / 10);

    int current_group = -1, current_material = -1, current_smoothing = -1, current_object = -1;
    std::vector<Corner> polygon;
    faces_.start.assign(1, 0);
    internal::LineCursor lines(text_);
    std::string_view line;
    while (lines.next_content(line, '#')) {
      line_number_ = lines.number();
      std::string_view rest = line;
      const std::string_view keyword = next_token(rest);
      if (keyword.empty()) continue;
      if (keyword == "v") {
        const double x = parse_coordinate(next_token(rest), "x");
        const double y = parse_coordinate(next_token(rest), "y");
        const double z = parse_coordinate(next_token(rest), "z");
        // An optional w or r g b may follow; they must still be numbers.
        int extra = 0;
        for (std::string_view t = next_token(rest); !t.empty(); t = next_token(rest)) {
          parse_coordinate(t, "extra");
          if (++extra > 4) fail("vertex has more than 7 numbers");
        }
        x_.push_back(x);
        x_.push_back(y);
        x_.push_back(z);
      } else if (keyword == "f") {
        polygon.clear();
        for (std::string_view t = next_token(rest); !t.empty(); t = next_token(rest))
          polygon.push_back(parse_corner(t, static_cast<int>(polygon.size())));
        if (polygon.size() < 3)
          fail("face has " + std::to_string(polygon.size()) + " corner" +
               (polygon.size() == 1 ? "" : "s") + ", needs at least 3");
        if (current_group < 0) current_group = group_index("default");
        ++group_polygons_[current_group];
        ++polygons_;
        if (polygon.size() > 3) ++polygons_triangulated_;
        for (std::size_t k = 1; k + 1 < polygon.size(); ++k) {
          corners_.push_back(polygon[0].vertex);
          corners_.push_back(polygon[k].vertex);
          corners_.push_back(polygon[k + 1].vertex);
          groups_.push_back(current_group);
        }
        for (const Corner& c : polygon) {
          faces_.vertex.push_back(c.vertex);
          faces_.uv.push_back(c.uv);
          faces_.normal.push_back(c.normal);
          has_uvs_ |= c.uv >= 0;
          has_normals_ |= c.normal >= 0;
        }
        faces_.start.push_back(faces_.num_corners());
        faces_.material.of_polygon.push_back(current_material);
        faces_.smoothing.of_polygon.push_back(current_smoothing);
        faces_.object.of_polygon.push_back(current_object);
      } else if (keyword == "vt") {
        double uv[2] = {0, 0};
        parse_numbers(rest, 1, 3, "texture coordinate", uv);
        uv_.push_back(uv[0]);
        uv_.push_back(uv[1]);
      } else if (keyword == "vn") {
        double n[2];
        parse_numbers(rest, 3, 3, "normal", n);
        ++normal_slots_;
      } else if (keyword == "usemtl") {
        current_material = label_index(faces_.material, trim(rest));
      } else if (keyword == "s") {
        current_smoothing = label_index(faces_.smoothing, trim(rest));
      } else if (keyword == "o") {
        current_object = label_index(faces_.object, trim(rest));
      } else if (keyword == "mtllib") {
        faces_.material_libraries.push_back(resolved_library(trim(rest)));
      } else if (keyword == "g") {
        current_group = group_index(trim(rest));
      } else if (ignored_statements().count(keyword) == 0) {
        fail("unknown statement " + quoted(keyword) + " (expected v, f, g or another OBJ statement)");
      }
    }
    if (x_.empty()) throw InvalidInput(name_ + ": no vertices ('v' lines) in the file");
    if (corners_.empty()) throw InvalidInput(name_ + ": no faces ('f' lines) in the file");

    TriangleMesh mesh;
    const int nv = static_cast<int>(x_.size() / 3);
    const int nf = static_cast<int>(corners_.size() / 3);
    mesh.V = Eigen::Map<const MatrixX3dR>(x_.data(), nv, 3) * options.scale;
    mesh.F = Eigen::Map<const MatrixX3iR>(corners_.data(), nf, 3);
    mesh.face_group = std::move(groups_);
    mesh.group_names = group_names_;
    if (keeps_more_than_triangles()) mesh.polygons = std::make_shared<const PolygonFaces>(take_polygons());
    if (info) {
      info->source_vertices = nv;
      info->source_faces = polygons_;
      info->source_triangles = nf;
      info->polygons_triangulated = polygons_triangulated_;
      info->groups.clear();
      for (std::size_t g = 0; g < group_names_.size(); ++g)
        info->groups.emplace_back(group_names_[g], group_polygons_[g]);
    }
    return select_read_groups(std::move(mesh), options, name_);
  }

  // A plain triangle file with groups needs nothing beyond F and its groups;
  // anything else is kept for the writers.
  bool keeps_more_than_triangles() const {
    return polygons_triangulated_ > 0 || has_uvs_ || has_normals_ || !faces_.material.names.empty() ||
           !faces_.smoothing.names.empty() || !faces_.object.names.empty() || !faces_.material_libraries.empty();
  }

  PolygonFaces take_polygons() {
    PolygonFaces out = std::move(faces_);
    if (!has_uvs_) out.uv.clear();
    if (!has_normals_) out.normal.clear();
    out.normal_slots = has_normals_ ? normal_slots_ : 0;
    out.UV = Eigen::Map<const MatrixX2dR>(uv_.data(), static_cast<Eigen::Index>(uv_.size() / 2), 2);
    for (PolygonLabel* label : {&out.material, &out.smoothing, &out.object})
      if (label->names.empty()) label->of_polygon.clear();
    out.material_looks = material_looks(out);
    return out;
  }

  // The looks of the used materials from the libraries found beside the
  // file (the first library that defines a name wins, as in viewers);
  // empty where no library was found.
  static std::vector<MaterialLook> material_looks(const PolygonFaces& P) {
    std::vector<MaterialLook> looks(P.material.names.size());
    std::vector<char> found(looks.size(), 0);
    bool any = false;
    for (const std::string& library : P.material_libraries) {
      if (!std::filesystem::path(library).is_absolute()) continue;  // not found when read
      const std::map<std::string, MaterialLook> in_library = read_mtl(library);
      for (std::size_t m = 0; m < looks.size(); ++m) {
        const auto it = in_library.find(P.material.names[m]);
        if (found[m] || it == in_library.end()) continue;
        looks[m] = it->second;
        found[m] = 1;
        any = true;
      }
    }
    return any ? looks : std::vector<MaterialLook>();
  }

  // An `mtllib` name resolved against the OBJ's folder where the file is
  // there (so that a writer elsewhere can still point at it), else as written.
  std::string resolved_library(std::string_view written) const {
    if (written.empty()) fail("mtllib names no file");
    return internal::resolved_beside(written, std::filesystem::path(name_).parent_path());
  }

 private:
  std::string_view text_;
  std::string name_;
  int line_number_ = 0;
  std::vector<double> x_;
  std::vector<int> corners_;
  std::vector<int> groups_;
  std::vector<std::string> group_names_;
  std::vector<int> group_polygons_;
  PolygonFaces faces_;     // the polygons as read, kept where the file has more than triangles
  std::vector<double> uv_;  // u v pairs of the `vt` lines
  int normal_slots_ = 0;    // `vn` lines
  bool has_uvs_ = false, has_normals_ = false;
  std::unordered_map<std::string, int> group_lookup_;
  int polygons_ = 0;
  int polygons_triangulated_ = 0;
};

void append_double(std::string& out, double value) {
  char buffer[32];
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, value);
  TRYON_ASSERT(ec == std::errc(), "to_chars failed");
  out.append(buffer, end);
}

void append_int(std::string& out, long long value) {
  char buffer[24];
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, value);
  TRYON_ASSERT(ec == std::errc(), "to_chars failed");
  out.append(buffer, end);
}

}  // namespace

TriangleMesh parse_obj(std::string_view text, const std::string& name, const MeshReadOptions& options,
                       MeshReadInfo* info) {
  check_read_options(options);
  ObjParser parser(text, name);
  return parser.parse(options, info);
}

TriangleMesh read_obj(const std::filesystem::path& path, const MeshReadOptions& options, MeshReadInfo* info) {
  const std::string text = read_file_to_string(path);
  return parse_obj(text, path.string(), options, info);
}

namespace {

void append_vertices(std::string& buffer, const MatrixX3dR& V, const char* keyword) {
  for (Eigen::Index v = 0; v < V.rows(); ++v) {
    buffer += keyword;
    for (int k = 0; k < 3; ++k) {
      buffer += ' ';
      append_double(buffer, V(v, k));
    }
    buffer += '\n';
  }
}

// `keyword name` where polygon p's label differs from the last one written.
void append_label_change(std::string& buffer, const PolygonLabel& label, int p, int& last, const char* keyword) {
  if (label.empty() || label.of_polygon[p] == last) return;
  last = label.of_polygon[p];
  TRYON_ASSERT(last >= 0, "an OBJ cannot go back to no material, smoothing group or object");
  buffer += keyword;
  buffer += ' ';
  buffer += label.names[last];
  buffer += '\n';
}

// A material library as the written file should name it: relative to the
// folder it is written to where the reader resolved it to a file.
std::string library_reference(const std::string& library, const std::filesystem::path& directory) {
  const std::filesystem::path path(library);
  if (!path.is_absolute() || directory.empty()) return library;
  std::error_code ec;
  const std::filesystem::path from = std::filesystem::absolute(directory, ec).lexically_normal();
  const std::filesystem::path relative = path.lexically_relative(from);
  return relative.empty() ? library : relative.string();
}

void append_polygons(std::string& buffer, const TriangleMesh& mesh) {
  const PolygonFaces& P = *mesh.polygons;
  int group = -1, material = -1, smoothing = -1, object = -1;
  int f = 0;  // the polygon's first triangle, whose group is the polygon's
  for (int p = 0; p < P.num_polygons(); ++p) {
    append_label_change(buffer, P.object, p, object, "o");
    if (mesh.has_groups() && mesh.face_group[f] != group) {
      group = mesh.face_group[f];
      buffer += "g ";
      buffer += mesh.group_names[group];
      buffer += '\n';
    }
    append_label_change(buffer, P.material, p, material, "usemtl");
    append_label_change(buffer, P.smoothing, p, smoothing, "s");
    buffer += 'f';
    for (int c = P.start[p]; c < P.start[p + 1]; ++c) {
      buffer += ' ';
      append_int(buffer, P.vertex[c] + 1LL);
      const int uv = P.has_uvs() ? P.uv[c] : -1, normal = P.has_normals() ? P.normal[c] : -1;
      if (uv < 0 && normal < 0) continue;
      buffer += '/';
      if (uv >= 0) append_int(buffer, uv + 1LL);
      if (normal < 0) continue;
      buffer += '/';
      append_int(buffer, normal + 1LL);
    }
    buffer += '\n';
    f += P.corners_of(p) - 2;
  }
}

void append_triangles(std::string& buffer, const TriangleMesh& mesh) {
  int group = -1;
  for (int f = 0; f < mesh.num_faces(); ++f) {
    if (mesh.has_groups() && mesh.face_group[f] != group) {
      group = mesh.face_group[f];
      buffer += "g ";
      buffer += mesh.group_names[group];
      buffer += '\n';
    }
    buffer += "f ";
    append_int(buffer, mesh.F(f, 0) + 1LL);
    buffer += ' ';
    append_int(buffer, mesh.F(f, 1) + 1LL);
    buffer += ' ';
    append_int(buffer, mesh.F(f, 2) + 1LL);
    buffer += '\n';
  }
}

}  // namespace

void write_obj(std::ostream& out, const TriangleMesh& mesh, const std::filesystem::path& directory) {
  std::string buffer;
  const std::size_t corners = mesh.has_polygons() ? mesh.polygons->vertex.size() : mesh.num_faces() * 3;
  buffer.reserve(static_cast<std::size_t>(mesh.num_vertices()) * 64 + corners * 20 + 64);
  buffer += "# written by tryon\n";
  if (mesh.has_polygons())
    for (const std::string& library : mesh.polygons->material_libraries)
      buffer += "mtllib " + library_reference(library, directory) + "\n";
  append_vertices(buffer, mesh.V, "v");
  if (mesh.has_polygons()) {
    const PolygonFaces& P = *mesh.polygons;
    for (Eigen::Index t = 0; t < P.UV.rows(); ++t) {
      buffer += "vt ";
      append_double(buffer, P.UV(t, 0));
      buffer += ' ';
      append_double(buffer, P.UV(t, 1));
      buffer += '\n';
    }
    append_vertices(buffer, slot_normals(P, mesh.V), "vn");
    append_polygons(buffer, mesh);
  } else {
    append_triangles(buffer, mesh);
  }
  out.write(buffer.data(), static_cast<std::streamsize>(buffer.size()));
}

}  // namespace tryon::io
