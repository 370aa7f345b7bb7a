#include "tryon/io/obj.h"

#include "tryon/core/atomic_file.h"
#include "tryon/core/errors.h"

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

// Statements we accept and ignore: texture/normal data, naming, materials,
// smoothing, and the free-form geometry statements of the OBJ specification.
const std::unordered_set<std::string_view>& ignored_statements() {
  static const std::unordered_set<std::string_view> set = {
      "vt",   "vn",      "vp",   "o",     "s",     "usemtl", "mtllib",   "l",        "p",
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

  // One face corner "v", "v/vt", "v//vn" or "v/vt/vn": returns the 0-based vertex.
  int parse_corner(std::string_view token, int polygon_corner) const {
    const std::size_t slash = token.find('/');
    const std::string_view head = token.substr(0, slash);
    long long index = 0;
    const auto [end, ec] = std::from_chars(head.data(), head.data() + head.size(), index);
    if (head.empty() || ec != std::errc() || end != head.data() + head.size())
      fail("face corner " + std::to_string(polygon_corner + 1) + " " + quoted(token) +
           " is not a vertex index");
    if (slash != std::string_view::npos) {
      // vt and vn references must at least be integers (or empty, as in v//vn).
      std::string_view rest = token.substr(slash + 1);
      for (int part = 0; part < 2 && !rest.empty(); ++part) {
        const std::size_t s2 = rest.find('/');
        const std::string_view ref = rest.substr(0, s2);
        long long dummy = 0;
        if (!ref.empty()) {
          const auto r = std::from_chars(ref.data(), ref.data() + ref.size(), dummy);
          if (r.ec != std::errc() || r.ptr != ref.data() + ref.size())
            fail("face corner " + quoted(token) + " has a malformed texture/normal index");
        }
        if (s2 == std::string_view::npos) {
          rest = {};
        } else {
          rest = rest.substr(s2 + 1);
          if (part == 1) fail("face corner " + quoted(token) + " has too many '/' parts");
        }
      }
    }
    const long long count = static_cast<long long>(x_.size() / 3);
    long long resolved = -1;
    if (index > 0) {
      resolved = index - 1;
      if (resolved >= count)
        fail("face corner " + std::to_string(polygon_corner + 1) + " uses vertex " +
             std::to_string(index) + ", but only " + std::to_string(count) +
             " vertices are defined before this line");
    } else if (index < 0) {
      resolved = count + index;
      if (resolved < 0)
        fail("face corner " + std::to_string(polygon_corner + 1) + " uses relative vertex " +
             std::to_string(index) + ", but only " + std::to_string(count) +
             " vertices are defined before this line");
    } else {
      fail("face corner " + std::to_string(polygon_corner + 1) +
           " uses vertex index 0 (OBJ indices start at 1)");
    }
    return static_cast<int>(resolved);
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

    int current_group = -1;
    std::vector<int> polygon;
    std::size_t pos = 0;
    line_number_ = 0;
    while (pos < text_.size()) {
      std::size_t eol = text_.find('\n', pos);
      if (eol == std::string_view::npos) eol = text_.size();
      std::string_view line = text_.substr(pos, eol - pos);
      pos = eol + 1;
      ++line_number_;
      const std::size_t hash = line.find('#');
      if (hash != std::string_view::npos) line = line.substr(0, hash);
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
          corners_.push_back(polygon[0]);
          corners_.push_back(polygon[k]);
          corners_.push_back(polygon[k + 1]);
          groups_.push_back(current_group);
        }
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
    if (info) {
      info->source_vertices = nv;
      info->source_faces = polygons_;
      info->source_triangles = nf;
      info->polygons_triangulated = polygons_triangulated_;
      info->groups.clear();
      for (std::size_t g = 0; g < group_names_.size(); ++g)
        info->groups.emplace_back(group_names_[g], group_polygons_[g]);
    }
    if (!options.groups.empty()) {
      try {
        mesh = select_groups(mesh, options.groups);
      } catch (const InvalidInput& e) {
        throw InvalidInput(name_ + ": " + e.what());
      }
    }
    return mesh;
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

void write_obj(std::ostream& out, const TriangleMesh& mesh) {
  std::string buffer;
  buffer.reserve(static_cast<std::size_t>(mesh.num_vertices()) * 64 + mesh.num_faces() * 24 + 64);
  buffer += "# written by tryon\n";
  for (int v = 0; v < mesh.num_vertices(); ++v) {
    buffer += "v ";
    append_double(buffer, mesh.V(v, 0));
    buffer += ' ';
    append_double(buffer, mesh.V(v, 1));
    buffer += ' ';
    append_double(buffer, mesh.V(v, 2));
    buffer += '\n';
  }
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
  out.write(buffer.data(), static_cast<std::streamsize>(buffer.size()));
}

}  // namespace tryon::io
