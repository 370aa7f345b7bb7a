#include "tryon/io/off.h"

#include "tryon/core/atomic_file.h"
#include "tryon/core/errors.h"

#include "text_scan.h"

#include <cmath>
#include <vector>

namespace tryon::io {

namespace {

using internal::next_token;
using internal::quoted;

class OffParser {
 public:
  OffParser(std::string_view text, const std::string& name) : lines_(text), text_(text), name_(name) {}

  TriangleMesh parse(const MeshReadOptions& options, MeshReadInfo* info) {
    if (text_.empty()) throw InvalidInput(name_ + ": file is empty");
    parse_header();
    std::vector<double> x;
    x.reserve(static_cast<std::size_t>(3 * num_vertices_));
    for (long long v = 0; v < num_vertices_; ++v) read_vertex(v, x);
    std::vector<int> corners;
    for (long long f = 0; f < num_faces_; ++f) read_face(f, corners);
    std::string_view line;
    if (lines_.next_content(line, '#'))
      fail("unexpected data after the " + std::to_string(num_faces_) + " faces the header declares");

    TriangleMesh mesh;
    const int nv = static_cast<int>(num_vertices_), nf = static_cast<int>(corners.size() / 3);
    mesh.V = Eigen::Map<const MatrixX3dR>(x.data(), nv, 3) * options.scale;
    mesh.F = Eigen::Map<const MatrixX3iR>(corners.data(), nf, 3);
    if (info) {
      info->source_vertices = nv;
      info->source_faces = static_cast<int>(num_faces_);
      info->source_triangles = nf;
      info->polygons_triangulated = polygons_triangulated_;
      info->groups.clear();
    }
    return mesh;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw InvalidInput(name_ + ":" + std::to_string(lines_.number()) + ": " + what);
  }

  // "[ST][C][N][4][n]OFF", then "nv nf ne" on the same line or the next.
  // Only the plain three-dimensional text form is read; the variants that
  // change what a vertex line holds (ST, C, N) add values after x y z, which
  // are allowed and skipped.
  void parse_header() {
    std::string_view line;
    if (!lines_.next_content(line, '#')) fail("no OFF header");
    std::string_view rest = line;
    const std::string_view magic = next_token(rest);
    if (magic.size() < 3 || magic.substr(magic.size() - 3) != "OFF")
      fail("expected an OFF header, found " + quoted(magic));
    const std::string_view prefix = magic.substr(0, magic.size() - 3);
    if (prefix.find('4') != std::string_view::npos || prefix.find('n') != std::string_view::npos)
      fail("only three-dimensional OFF files are read (header " + quoted(magic) + ")");
    if (prefix.find_first_not_of("STCN") != std::string_view::npos) fail("unknown OFF header " + quoted(magic));
    std::string_view after = rest;
    if (next_token(after) == "BINARY") fail("binary OFF files are not read; convert it to text OFF, PLY or OBJ");
    if (internal::trim(rest).empty() && !lines_.next_content(rest, '#'))
      fail("the file ends before the vertex and face counts");
    long long counts[3] = {0, 0, 0};
    int given = 0;
    for (std::string_view t = next_token(rest); !t.empty(); t = next_token(rest)) {
      if (given == 3 || !internal::parse_integer(t, counts[given]) || counts[given] < 0)
        fail("expected the counts 'vertices faces edges', found " + quoted(t));
      ++given;
    }
    if (given < 2) fail("expected the counts 'vertices faces edges'");
    num_vertices_ = counts[0];
    num_faces_ = counts[1];
    if (num_vertices_ == 0) fail("the header declares no vertices");
    if (num_faces_ == 0) fail("the header declares no faces");
    // Corrupt counts must not drive allocation: every vertex line needs at
    // least six characters ("0 0 0\n"), every face line eight ("3 0 1 2\n").
    const long double needed = static_cast<long double>(num_vertices_) * 6 + static_cast<long double>(num_faces_) * 8;
    if (needed > static_cast<long double>(text_.size()) || num_vertices_ > kMaxElements || num_faces_ > kMaxElements)
      fail("the header declares " + std::to_string(num_vertices_) + " vertices and " + std::to_string(num_faces_) +
           " faces, more than the " + std::to_string(text_.size()) + "-byte file can hold");
  }

  void read_vertex(long long v, std::vector<double>& x) {
    std::string_view line;
    if (!lines_.next_content(line, '#'))
      fail("the file ends after " + std::to_string(v) + " of the " + std::to_string(num_vertices_) + " vertices");
    for (int k = 0; k < 3; ++k) {
      const std::string_view t = next_token(line);
      double value = 0;
      if (t.empty()) fail("vertex " + std::to_string(v) + " has " + std::to_string(k) + " coordinates, needs x y z");
      if (!internal::parse_number(t, value)) fail("vertex " + std::to_string(v) + ": " + quoted(t) + " is not a number");
      if (!std::isfinite(value)) fail("vertex " + std::to_string(v) + ": coordinate " + quoted(t) + " is not finite");
      x.push_back(value);
    }
    // Normals, colours or texture coordinates may follow (NOFF, COFF, STOFF).
    int extra = 0;
    for (std::string_view t = next_token(line); !t.empty(); t = next_token(line)) {
      double value = 0;
      if (!internal::parse_number(t, value)) fail("vertex " + std::to_string(v) + ": " + quoted(t) + " is not a number");
      if (++extra > 9) fail("vertex " + std::to_string(v) + " has more than 12 numbers");
    }
  }

  void read_face(long long f, std::vector<int>& corners) {
    std::string_view line;
    if (!lines_.next_content(line, '#'))
      fail("the file ends after " + std::to_string(f) + " of the " + std::to_string(num_faces_) + " faces");
    const std::string face = "face " + std::to_string(f);
    const std::string_view count_token = next_token(line);
    long long n = 0;
    if (!internal::parse_integer(count_token, n)) fail(face + ": the corner count " + quoted(count_token) + " is not an integer");
    if (n < 3) fail(face + " has " + std::to_string(n) + " corners, needs at least 3");
    if (n > kMaxElements) fail(face + " declares " + std::to_string(n) + " corners");
    polygon_.clear();
    for (long long k = 0; k < n; ++k) {
      const std::string_view t = next_token(line);
      long long index = 0;
      if (t.empty()) fail(face + " declares " + std::to_string(n) + " corners but lists " + std::to_string(k));
      if (!internal::parse_integer(t, index)) fail(face + ": vertex index " + quoted(t) + " is not an integer");
      if (index < 0 || index >= num_vertices_)
        fail(face + " uses vertex " + std::to_string(index) + ", the file has " + std::to_string(num_vertices_) +
             " vertices (0-based)");
      polygon_.push_back(static_cast<int>(index));
    }
    // A colour may follow (three or four numbers, or a colour-map index).
    int extra = 0;
    for (std::string_view t = next_token(line); !t.empty(); t = next_token(line)) {
      double value = 0;
      if (!internal::parse_number(t, value)) fail(face + ": " + quoted(t) + " is not a number");
      if (++extra > 4) fail(face + " has more numbers than its " + std::to_string(n) + " corners and a colour");
    }
    if (n > 3) ++polygons_triangulated_;
    for (std::size_t k = 1; k + 1 < polygon_.size(); ++k) {
      corners.push_back(polygon_[0]);
      corners.push_back(polygon_[k]);
      corners.push_back(polygon_[k + 1]);
    }
  }

  // Counts beyond this cannot index a TriangleMesh (int indices).
  static constexpr long long kMaxElements = 1LL << 30;

  internal::LineCursor lines_;
  std::string_view text_;
  std::string name_;
  long long num_vertices_ = 0, num_faces_ = 0;
  int polygons_triangulated_ = 0;
  std::vector<int> polygon_;
};

}  // namespace

TriangleMesh parse_off(std::string_view text, const std::string& name, const MeshReadOptions& options,
                       MeshReadInfo* info) {
  check_read_options(options);
  return OffParser(text, name).parse(options, info);
}

TriangleMesh read_off(const std::filesystem::path& path, const MeshReadOptions& options, MeshReadInfo* info) {
  return parse_off(read_file_to_string(path), path.string(), options, info);
}

}  // namespace tryon::io
