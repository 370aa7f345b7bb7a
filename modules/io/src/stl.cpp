#include "tryon/io/stl.h"

#include "tryon/core/atomic_file.h"
#include "tryon/core/errors.h"

#include "text_scan.h"

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <unordered_map>
#include <vector>

namespace tryon::io {

namespace {

using internal::next_token;
using internal::quoted;

using Point = std::array<double, 3>;

// Corners with the same position become one vertex: exact equality of the
// coordinates as read (0.0 and -0.0 are the same position), nothing within a
// tolerance, so no two distinct points are ever merged.
class VertexWelder {
 public:
  int index_of(Point p) {
    for (double& c : p)
      if (c == 0) c = 0;  // -0.0 -> 0.0
    const auto [it, inserted] = index_.try_emplace(p, static_cast<int>(x_.size() / 3));
    if (inserted) x_.insert(x_.end(), p.begin(), p.end());
    return it->second;
  }
  const std::vector<double>& coordinates() const { return x_; }

 private:
  struct Hash {
    std::size_t operator()(const Point& p) const {
      std::size_t h = 1469598103934665603ull;
      for (double c : p) {
        std::uint64_t bits;
        std::memcpy(&bits, &c, 8);
        h = (h ^ bits) * 1099511628211ull;
      }
      return h;
    }
  };
  std::unordered_map<Point, int, Hash> index_;
  std::vector<double> x_;
};

struct Soup {
  VertexWelder welder;
  std::vector<int> corners;
  int facets = 0;
};

TriangleMesh finish(Soup& soup, const MeshReadOptions& options, MeshReadInfo* info) {
  TriangleMesh mesh;
  const std::vector<double>& x = soup.welder.coordinates();
  mesh.V = Eigen::Map<const MatrixX3dR>(x.data(), static_cast<int>(x.size() / 3), 3) * options.scale;
  mesh.F = Eigen::Map<const MatrixX3iR>(soup.corners.data(), static_cast<int>(soup.corners.size() / 3), 3);
  if (info) {
    info->source_vertices = 3 * soup.facets;  // STL stores every corner
    info->source_faces = soup.facets;
    info->source_triangles = soup.facets;
    info->polygons_triangulated = 0;
    info->groups.clear();
  }
  return mesh;
}

// 80-byte header, uint32 facet count, then per facet 12 little-endian floats
// (normal, three corners) and a 16-bit attribute.
constexpr std::size_t kBinaryHeader = 84, kBinaryFacet = 50;

std::uint32_t binary_facet_count(std::string_view data) {
  std::uint32_t n = 0;
  std::memcpy(&n, data.data() + 80, 4);  // little-endian hosts (as write_ply)
  return n;
}

bool is_binary_size(std::string_view data) {
  return data.size() >= kBinaryHeader &&
         data.size() == kBinaryHeader + kBinaryFacet * static_cast<std::size_t>(binary_facet_count(data));
}

TriangleMesh parse_binary(std::string_view data, const std::string& name, const MeshReadOptions& options,
                          MeshReadInfo* info) {
  const std::uint32_t n = binary_facet_count(data);
  if (n == 0) throw InvalidInput(name + ": the binary STL holds no facets");
  if (n > (1u << 30)) throw InvalidInput(name + ": the binary STL declares " + std::to_string(n) + " facets");
  Soup soup;
  soup.corners.reserve(3 * static_cast<std::size_t>(n));
  for (std::uint32_t f = 0; f < n; ++f) {
    const char* facet = data.data() + kBinaryHeader + kBinaryFacet * f;
    for (int k = 0; k < 3; ++k) {
      Point p;
      for (int c = 0; c < 3; ++c) {
        float value;
        std::memcpy(&value, facet + 12 * (k + 1) + 4 * c, 4);
        if (!std::isfinite(value))
          throw InvalidInput(name + ": facet " + std::to_string(f) + " (byte " +
                             std::to_string(kBinaryHeader + kBinaryFacet * f) + "): corner " + std::to_string(k + 1) +
                             " has a non-finite coordinate");
        p[c] = value;
      }
      soup.corners.push_back(soup.welder.index_of(p));
    }
    ++soup.facets;
  }
  return finish(soup, options, info);
}

class AsciiStlParser {
 public:
  AsciiStlParser(std::string_view text, const std::string& name) : lines_(text), name_(name) {}

  TriangleMesh parse(const MeshReadOptions& options, MeshReadInfo* info) {
    std::string_view line;
    while (lines_.next_content(line, '\0')) {
      std::string_view rest = line;
      const std::string_view keyword = next_token(rest);
      if (keyword != "solid") fail("expected 'solid' or the end of the file, found " + quoted(keyword));
      read_solid();
    }
    if (soup_.facets == 0) throw InvalidInput(name_ + ": no facets in the file");
    return finish(soup_, options, info);
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw InvalidInput(name_ + ":" + std::to_string(lines_.number()) + ": " + what);
  }

  // The next line's keyword(s) must be `expected`; returns what follows them.
  std::string_view expect(std::initializer_list<std::string_view> expected) {
    std::string_view line;
    std::string wanted;
    for (std::string_view e : expected) wanted += (wanted.empty() ? "" : " ") + std::string(e);
    if (!lines_.next_content(line, '\0')) fail("the file ends where '" + wanted + "' was expected");
    std::string_view rest = line;
    for (std::string_view e : expected) {
      const std::string_view t = next_token(rest);
      if (t != e) fail("expected '" + wanted + "', found " + quoted(internal::trim(line)));
    }
    return rest;
  }

  Point read_numbers(std::string_view rest, const std::string& what, bool finite) {
    Point p;
    for (int c = 0; c < 3; ++c) {
      const std::string_view t = next_token(rest);
      if (!internal::parse_number(t, p[c])) fail(what + ": expected three numbers, found " + quoted(t));
      if (finite && !std::isfinite(p[c])) fail(what + ": coordinate " + quoted(t) + " is not finite");
    }
    if (!next_token(rest).empty()) fail(what + ": more than three numbers");
    return p;
  }

  void read_solid() {
    std::string_view line;
    while (true) {
      if (!lines_.next_content(line, '\0')) fail("the file ends inside a solid (no 'endsolid')");
      std::string_view rest = line;
      const std::string_view keyword = next_token(rest);
      if (keyword == "endsolid") return;
      if (keyword != "facet") fail("expected 'facet' or 'endsolid', found " + quoted(keyword));
      if (next_token(rest) != "normal") fail("expected 'facet normal nx ny nz'");
      read_numbers(rest, "facet normal", false);
      read_facet_loop();
    }
  }

  void read_facet_loop() {
    expect({"outer", "loop"});
    const std::string facet = "facet " + std::to_string(soup_.facets);
    for (int k = 0; k < 3; ++k) {
      const Point p = read_numbers(expect({"vertex"}), facet + " vertex " + std::to_string(k + 1), true);
      soup_.corners.push_back(soup_.welder.index_of(p));
    }
    std::string_view line;
    if (!lines_.next_content(line, '\0')) fail("the file ends inside " + facet);
    std::string_view rest = line;
    const std::string_view keyword = next_token(rest);
    if (keyword == "vertex") fail(facet + " has more than three vertices (STL facets are triangles)");
    if (keyword != "endloop") fail("expected 'endloop', found " + quoted(keyword));
    expect({"endfacet"});
    ++soup_.facets;
  }

  internal::LineCursor lines_;
  std::string name_;
  Soup soup_;
};

}  // namespace

TriangleMesh parse_stl(std::string_view data, const std::string& name, const MeshReadOptions& options,
                       MeshReadInfo* info) {
  check_read_options(options);
  if (data.empty()) throw InvalidInput(name + ": file is empty");
  // A binary file is recognised by its exact size: its 80-byte header may
  // itself begin with "solid".
  if (is_binary_size(data)) return parse_binary(data, name, options, info);
  std::string_view start = data.substr(0, 512);
  if (internal::next_token(start) == "solid" && data.find('\0') == std::string_view::npos)
    return AsciiStlParser(data, name).parse(options, info);
  if (data.size() >= kBinaryHeader)
    throw InvalidInput(name + ": neither ASCII STL (no 'solid' at the start) nor binary STL (the header declares " +
                       std::to_string(binary_facet_count(data)) + " facets, which need " +
                       std::to_string(kBinaryHeader + kBinaryFacet * static_cast<std::size_t>(binary_facet_count(data))) +
                       " bytes, but the file has " + std::to_string(data.size()) + ")");
  throw InvalidInput(name + ": not an STL file (" + std::to_string(data.size()) + " bytes, no 'solid' at the start)");
}

TriangleMesh read_stl(const std::filesystem::path& path, const MeshReadOptions& options, MeshReadInfo* info) {
  return parse_stl(read_file_to_string(path), path.string(), options, info);
}

}  // namespace tryon::io
