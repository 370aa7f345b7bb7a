#include "tryon/io/ply.h"

#include "tryon/core/atomic_file.h"
#include "tryon/core/errors.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ostream>
#include <sstream>

namespace tryon::io {

namespace {

bool is_little_endian() {
  const uint16_t one = 1;
  unsigned char first;
  std::memcpy(&first, &one, 1);
  return first == 1;
}

enum class Format { Ascii, BinaryLittle, BinaryBig };
enum class Type { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };

int size_of(Type t) {
  switch (t) {
    case Type::Int8: case Type::UInt8: return 1;
    case Type::Int16: case Type::UInt16: return 2;
    case Type::Int32: case Type::UInt32: case Type::Float32: return 4;
    case Type::Float64: return 8;
  }
  return 0;
}

bool parse_type(const std::string& s, Type& t) {
  static const std::pair<const char*, Type> names[] = {
      {"char", Type::Int8},     {"int8", Type::Int8},     {"uchar", Type::UInt8},   {"uint8", Type::UInt8},
      {"short", Type::Int16},   {"int16", Type::Int16},   {"ushort", Type::UInt16}, {"uint16", Type::UInt16},
      {"int", Type::Int32},     {"int32", Type::Int32},   {"uint", Type::UInt32},   {"uint32", Type::UInt32},
      {"float", Type::Float32}, {"float32", Type::Float32}, {"double", Type::Float64}, {"float64", Type::Float64}};
  for (const auto& [name, type] : names)
    if (s == name) {
      t = type;
      return true;
    }
  return false;
}

struct Property {
  std::string name;
  bool is_list = false;
  Type count_type = Type::UInt8;  // lists only
  Type type = Type::Float32;
};

struct Element {
  std::string name;
  long long count = 0;
  std::vector<Property> properties;
};

// A value for a message: integers without a fraction, others as %g.
std::string number_text(double v) {
  char buf[40];
  if (std::abs(v) < 1e15 && v == std::floor(v))
    std::snprintf(buf, sizeof buf, "%.0f", v);
  else
    std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

class PlyParser {
 public:
  PlyParser(std::string_view data, const std::string& name) : data_(data), name_(name) {}

  [[noreturn]] void fail_line(const std::string& what) const {
    throw InvalidInput(name_ + ":" + std::to_string(line_) + ": " + what);
  }
  [[noreturn]] void fail_binary(const std::string& element, long long index, const std::string& what) const {
    throw InvalidInput(name_ + ": " + element + " " + std::to_string(index) + " (byte " + std::to_string(pos_) +
                       "): " + what);
  }

  TriangleMesh parse(const MeshReadOptions& options, MeshReadInfo* info) {
    if (data_.empty()) throw InvalidInput(name_ + ": file is empty");
    parse_header();
    const Element* vertex = nullptr;
    const Element* face = nullptr;
    for (const Element& e : elements_) {
      if (e.name == "vertex") vertex = &e;
      if (e.name == "face") face = &e;
    }
    if (!vertex || vertex->count == 0) throw InvalidInput(name_ + ": no vertices in the file");
    if (!face || face->count == 0) throw InvalidInput(name_ + ": no faces in the file");
    // Corrupt counts must not drive allocation: each element needs at least
    // one byte (binary) or two characters (ASCII) per property.
    long double least = 0;
    for (const Element& e : elements_) {
      if (e.count > 0 && e.properties.empty()) {
        line_ = header_lines_;
        fail_line("element '" + e.name.substr(0, 30) + "' declares " + std::to_string(e.count) +
                  " records but no properties");
      }
      least += static_cast<long double>(e.count) * e.properties.size() * (format_ == Format::Ascii ? 2 : 1);
    }
    if (least > static_cast<long double>(data_.size() - pos_)) {
      line_ = header_lines_;
      fail_line("the header declares more elements than the " + std::to_string(data_.size()) +
                "-byte file can hold");
    }
    int xyz[3] = {-1, -1, -1};
    for (std::size_t p = 0; p < vertex->properties.size(); ++p) {
      const std::string& n = vertex->properties[p].name;
      if (n == "x") xyz[0] = static_cast<int>(p);
      if (n == "y") xyz[1] = static_cast<int>(p);
      if (n == "z") xyz[2] = static_cast<int>(p);
    }
    if (xyz[0] < 0 || xyz[1] < 0 || xyz[2] < 0) throw InvalidInput(name_ + ": vertex element lacks x, y or z");
    int indices = -1;
    for (std::size_t p = 0; p < face->properties.size(); ++p) {
      const Property& prop = face->properties[p];
      if (prop.is_list && (prop.name == "vertex_indices" || prop.name == "vertex_index")) indices = static_cast<int>(p);
    }
    if (indices < 0) throw InvalidInput(name_ + ": face element lacks a vertex_indices list");
    // Per-corner texture coordinates: MeshLab's face list `texcoord` (u v per corner).
    int texcoord = -1;
    for (std::size_t p = 0; p < face->properties.size(); ++p)
      if (face->properties[p].is_list && face->properties[p].name == "texcoord") texcoord = static_cast<int>(p);
    PolygonFaces faces;
    faces.start.push_back(0);
    std::vector<double> uv;

    std::vector<double> x;
    std::vector<int> corners;
    std::vector<long long> polygon;
    std::vector<double> uv_list;
    int polygons = 0, triangulated = 0;
    for (const Element& e : elements_) {
      const bool is_vertex = &e == vertex, is_face = &e == face;
      if (is_vertex) x.reserve(static_cast<std::size_t>(3 * e.count));
      for (long long i = 0; i < e.count; ++i) {
        start_record();
        for (std::size_t p = 0; p < e.properties.size(); ++p) {
          const Property& prop = e.properties[p];
          if (prop.is_list) {
            const double n = read_value(prop.count_type, e.name, i);
            if (!(n >= 0) || n != std::floor(n) || n > 1e6) report(e.name, i, "list size " + std::to_string(n) + " is invalid");
            const bool is_texcoord = is_face && static_cast<int>(p) == texcoord;
            if (is_texcoord) uv_list.clear();
            else polygon.clear();
            for (long long k = 0; k < static_cast<long long>(n); ++k) {
              const double v = read_value(prop.type, e.name, i);
              if (is_texcoord) {
                if (!std::isfinite(v)) report(e.name, i, "texture coordinate is not finite");
                uv_list.push_back(v);
              }
              if (is_face && static_cast<int>(p) == indices) {
                if (v != std::floor(v)) report(e.name, i, "vertex index " + std::to_string(v) + " is not an integer");
                // Range-checked as a double: casting 1e300 to an integer is undefined.
                if (v < 0 || v >= static_cast<double>(vertex->count))
                  report(e.name, i, "face uses vertex " + number_text(v) + ", the file has " +
                                        std::to_string(vertex->count) + " vertices");
                polygon.push_back(static_cast<long long>(v));
              }
            }
            if (is_face && static_cast<int>(p) == indices) {
              if (polygon.size() < 3)
                report(e.name, i, "face has " + std::to_string(polygon.size()) + " corners, needs at least 3");
              for (long long v : polygon)
                if (v < 0 || v >= vertex->count)
                  report(e.name, i, "face uses vertex " + std::to_string(v) + ", the file has " +
                                        std::to_string(vertex->count) + " vertices");
              ++polygons;
              if (polygon.size() > 3) ++triangulated;
              for (long long v : polygon) faces.vertex.push_back(static_cast<int>(v));
              faces.start.push_back(faces.num_corners());
              for (std::size_t k = 1; k + 1 < polygon.size(); ++k) {
                corners.push_back(static_cast<int>(polygon[0]));
                corners.push_back(static_cast<int>(polygon[k]));
                corners.push_back(static_cast<int>(polygon[k + 1]));
              }
            }
          } else {
            const double v = read_value(prop.type, e.name, i);
            if (is_vertex && (static_cast<int>(p) == xyz[0] || static_cast<int>(p) == xyz[1] || static_cast<int>(p) == xyz[2])) {
              if (!std::isfinite(v)) report(e.name, i, "coordinate " + prop.name + " is not finite");
              coordinate_[static_cast<int>(p) == xyz[0] ? 0 : static_cast<int>(p) == xyz[1] ? 1 : 2] = v;
            }
          }
        }
        end_record(e.name, i);
        if (is_vertex) x.insert(x.end(), coordinate_, coordinate_ + 3);
        if (is_face && texcoord >= 0) {
          const std::size_t corners_here = static_cast<std::size_t>(faces.corners_of(faces.num_polygons() - 1));
          if (uv_list.size() != 2 * corners_here)
            report(e.name, i, "texcoord has " + std::to_string(uv_list.size()) + " values for " +
                                  std::to_string(corners_here) + " corners (needs u v per corner)");
          uv.insert(uv.end(), uv_list.begin(), uv_list.end());
        }
      }
    }
    TriangleMesh mesh;
    const int nv = static_cast<int>(x.size() / 3), nf = static_cast<int>(corners.size() / 3);
    mesh.V = Eigen::Map<const MatrixX3dR>(x.data(), nv, 3) * options.scale;
    mesh.F = Eigen::Map<const MatrixX3iR>(corners.data(), nf, 3);
    if (triangulated > 0 || texcoord >= 0) {
      if (texcoord >= 0) {
        faces.UV = Eigen::Map<const MatrixX2dR>(uv.data(), static_cast<Eigen::Index>(uv.size() / 2), 2);
        faces.uv.resize(faces.vertex.size());
        for (std::size_t c = 0; c < faces.uv.size(); ++c) faces.uv[c] = static_cast<int>(c);
      }
      mesh.polygons = std::make_shared<const PolygonFaces>(std::move(faces));
    }
    if (info) {
      info->source_vertices = nv;
      info->source_faces = polygons;
      info->source_triangles = nf;
      info->polygons_triangulated = triangulated;
      info->groups.clear();
    }
    return mesh;
  }

 private:
  // Reads the next header line (without its end), advancing pos_.
  bool next_header_line(std::string& line) {
    if (pos_ >= data_.size()) return false;
    std::size_t eol = data_.find('\n', pos_);
    if (eol == std::string_view::npos) eol = data_.size();
    line.assign(data_.substr(pos_, eol - pos_));
    if (!line.empty() && line.back() == '\r') line.pop_back();
    pos_ = std::min(eol + 1, data_.size());  // a last line without '\n' ends at the end of the data
    ++line_;
    return true;
  }

  void parse_header() {
    std::string line;
    if (!next_header_line(line) || line != "ply") fail_line("not a PLY file (no 'ply' magic)");
    bool have_format = false;
    while (true) {
      if (!next_header_line(line)) fail_line("the header does not end (no end_header)");
      std::istringstream tokens(line);
      std::string word;
      tokens >> word;
      if (word == "end_header") break;
      if (word.empty() || word == "comment" || word == "obj_info") continue;
      // Blender 2.4's exporter writes its banner without the comment keyword.
      if (word == "Created" && line.find("Blender") != std::string::npos) continue;
      if (word == "format") {
        std::string fmt, version;
        tokens >> fmt >> version;
        if (fmt == "ascii") format_ = Format::Ascii;
        else if (fmt == "binary_little_endian") format_ = Format::BinaryLittle;
        else if (fmt == "binary_big_endian") format_ = Format::BinaryBig;
        else fail_line("unknown format '" + fmt + "'");
        have_format = true;
      } else if (word == "element") {
        Element e;
        std::string count;
        tokens >> e.name >> count;
        const auto [end, ec] = std::from_chars(count.data(), count.data() + count.size(), e.count);
        if (e.name.empty() || ec != std::errc() || end != count.data() + count.size() || e.count < 0)
          fail_line("malformed element line (expected: element NAME COUNT)");
        elements_.push_back(std::move(e));
      } else if (word == "property") {
        if (elements_.empty()) fail_line("property before any element");
        Property p;
        std::string type;
        tokens >> type;
        if (type == "list") {
          p.is_list = true;
          std::string count_type, item_type;
          tokens >> count_type >> item_type;
          if (!parse_type(count_type, p.count_type) || !parse_type(item_type, p.type))
            fail_line("unknown list types '" + count_type + " " + item_type + "'");
        } else if (!parse_type(type, p.type)) {
          fail_line("unknown property type '" + type + "'");
        }
        tokens >> p.name;
        if (p.name.empty()) fail_line("property without a name");
        elements_.back().properties.push_back(std::move(p));
      } else {
        fail_line("unknown header keyword '" + word.substr(0, 30) + "'");
      }
    }
    if (!have_format) fail_line("the header has no format line");
    header_lines_ = line_;
  }

  [[noreturn]] void report(const std::string& element, long long index, const std::string& what) const {
    if (format_ == Format::Ascii) fail_line(element + " " + std::to_string(index) + ": " + what);
    fail_binary(element, index, what);
  }

  // ASCII: one record per line.
  void start_record() {
    if (format_ != Format::Ascii) return;
    // Skip blank lines between records.
    while (true) {
      if (pos_ >= data_.size()) {
        record_ = {};
        ++line_;
        return;
      }
      std::size_t eol = data_.find('\n', pos_);
      if (eol == std::string_view::npos) eol = data_.size();
      record_ = data_.substr(pos_, eol - pos_);
      pos_ = eol + 1;
      ++line_;
      if (record_.find_first_not_of(" \t\r") != std::string_view::npos) return;
    }
  }

  void end_record(const std::string& element, long long index) {
    if (format_ != Format::Ascii) return;
    if (record_.find_first_not_of(" \t\r") != std::string_view::npos)
      report(element, index, "unexpected extra values on the line");
  }

  double read_value(Type t, const std::string& element, long long index) {
    if (format_ == Format::Ascii) {
      std::size_t i = 0;
      while (i < record_.size() && (record_[i] == ' ' || record_[i] == '\t' || record_[i] == '\r')) ++i;
      std::size_t j = i;
      while (j < record_.size() && record_[j] != ' ' && record_[j] != '\t' && record_[j] != '\r') ++j;
      const std::string_view token = record_.substr(i, j - i);
      record_.remove_prefix(j);
      if (token.empty()) report(element, index, "too few values on the line");
      double v = 0;
      const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), v);
      if (ec != std::errc() || end != token.data() + token.size())
        report(element, index, "'" + std::string(token.substr(0, 30)) + "' is not a number");
      return v;
    }
    const int n = size_of(t);
    if (pos_ + n > data_.size()) report(element, index, "the file ends inside the data (truncated)");
    unsigned char bytes[8];
    std::memcpy(bytes, data_.data() + pos_, n);
    pos_ += n;
    const bool little = format_ == Format::BinaryLittle;
    if (little != is_little_endian()) std::reverse(bytes, bytes + n);
    switch (t) {
      case Type::Int8: { int8_t v; std::memcpy(&v, bytes, 1); return v; }
      case Type::UInt8: { uint8_t v; std::memcpy(&v, bytes, 1); return v; }
      case Type::Int16: { int16_t v; std::memcpy(&v, bytes, 2); return v; }
      case Type::UInt16: { uint16_t v; std::memcpy(&v, bytes, 2); return v; }
      case Type::Int32: { int32_t v; std::memcpy(&v, bytes, 4); return v; }
      case Type::UInt32: { uint32_t v; std::memcpy(&v, bytes, 4); return v; }
      case Type::Float32: { float v; std::memcpy(&v, bytes, 4); return v; }
      case Type::Float64: { double v; std::memcpy(&v, bytes, 8); return v; }
    }
    return 0;
  }

  std::string_view data_;
  std::string name_;
  std::size_t pos_ = 0;
  int line_ = 0;
  int header_lines_ = 0;
  Format format_ = Format::Ascii;
  std::vector<Element> elements_;
  std::string_view record_;
  double coordinate_[3] = {0, 0, 0};
};

}  // namespace

TriangleMesh parse_ply(std::string_view data, const std::string& name, const MeshReadOptions& options,
                       MeshReadInfo* info) {
  check_read_options(options);
  PlyParser parser(data, name);
  return parser.parse(options, info);
}

TriangleMesh read_ply(const std::filesystem::path& path, const MeshReadOptions& options, MeshReadInfo* info) {
  const std::string data = read_file_to_string(path);
  return parse_ply(data, path.string(), options, info);
}

namespace {

// The faces a PLY is written with: the mesh's polygons where it has them
// (shared, not copied), else its triangles as polygons.
std::shared_ptr<const PolygonFaces> faces_to_write(const TriangleMesh& mesh) {
  if (mesh.has_polygons()) return mesh.polygons;
  auto P = std::make_shared<PolygonFaces>();
  P->start.resize(static_cast<std::size_t>(mesh.num_faces()) + 1);
  P->vertex.assign(mesh.F.data(), mesh.F.data() + 3 * static_cast<std::size_t>(mesh.num_faces()));
  for (std::size_t f = 0; f < P->start.size(); ++f) P->start[f] = static_cast<int>(3 * f);
  return P;
}

template <typename T>
void put(char*& p, T value) {
  std::memcpy(p, &value, sizeof value);
  p += sizeof value;
}

}  // namespace

void write_ply(std::ostream& out, const TriangleMesh& mesh) {
  const std::shared_ptr<const PolygonFaces> faces = faces_to_write(mesh);
  const PolygonFaces& P = *faces;
  int most_corners = 0;
  for (int f = 0; f < P.num_polygons(); ++f) most_corners = std::max(most_corners, P.corners_of(f));
  // A count of more than 255 needs a wider count type than uchar.
  const bool wide = 2 * most_corners > 255;
  std::ostringstream header;
  header << "ply\nformat binary_little_endian 1.0\ncomment written by tryon\nelement vertex " << mesh.num_vertices()
         << "\nproperty double x\nproperty double y\nproperty double z\nelement face " << P.num_polygons()
         << "\nproperty list " << (wide ? "int" : "uchar") << " int vertex_indices\n";
  if (P.has_uvs()) header << "property list " << (wide ? "int" : "uchar") << " double texcoord\n";
  header << "end_header\n";
  const std::string h = header.str();
  const std::size_t count_bytes = wide ? 4 : 1;
  std::string body;
  body.resize(static_cast<std::size_t>(mesh.num_vertices()) * 24 +
              static_cast<std::size_t>(P.num_polygons()) * count_bytes * (P.has_uvs() ? 2 : 1) +
              P.vertex.size() * (4 + (P.has_uvs() ? 16 : 0)));
  char* p = body.data();
  // Little-endian hosts only write bytes as they are; others would swap here.
  TRYON_ASSERT(is_little_endian(), "write_ply supports little-endian hosts only");
  for (int v = 0; v < mesh.num_vertices(); ++v)
    for (int k = 0; k < 3; ++k) put(p, mesh.V(v, k));
  for (int f = 0; f < P.num_polygons(); ++f) {
    const int n = P.corners_of(f);
    if (wide) put(p, static_cast<std::int32_t>(n));
    else put(p, static_cast<std::uint8_t>(n));
    for (int c = P.start[f]; c < P.start[f + 1]; ++c) put(p, static_cast<std::int32_t>(P.vertex[c]));
    if (!P.has_uvs()) continue;
    if (wide) put(p, static_cast<std::int32_t>(2 * n));
    else put(p, static_cast<std::uint8_t>(2 * n));
    // A corner without a texture coordinate (possible in OBJ, not in PLY) gets (0, 0).
    for (int c = P.start[f]; c < P.start[f + 1]; ++c) {
      put(p, P.uv[c] >= 0 ? P.UV(P.uv[c], 0) : 0.0);
      put(p, P.uv[c] >= 0 ? P.UV(P.uv[c], 1) : 0.0);
    }
  }
  TRYON_ASSERT(p == body.data() + body.size(), "write_ply sized its buffer wrongly");
  out.write(h.data(), static_cast<std::streamsize>(h.size()));
  out.write(body.data(), static_cast<std::streamsize>(body.size()));
}

}  // namespace tryon::io
