#include "tryon/io/mhclo.h"

#include "tryon/core/atomic_file.h"
#include "tryon/core/errors.h"

#include <cmath>
#include <sstream>

namespace tryon::io {

MhcloFitting read_mhclo(const std::filesystem::path& path) {
  const std::string text = read_file_to_string(path);
  const std::string name = path.string();
  MhcloFitting fit;
  std::istringstream in(text);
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
    const bool numeric = std::isdigit(static_cast<unsigned char>(first[0])) || first[0] == '-';
    if (section == Section::Verts && numeric) {
      std::vector<double> values;
      std::istringstream all(line);
      double v;
      while (all >> v) values.push_back(v);
      if (!all.eof()) fail("malformed number in a verts row");
      MhcloFitting::Row row;
      if (values.size() == 1) {
        row.vertex = {static_cast<int>(values[0]), 0, 0};
      } else if (values.size() == 9) {
        for (int k = 0; k < 3; ++k) {
          row.vertex[k] = static_cast<int>(values[k]);
          if (values[k] != std::floor(values[k]) || values[k] < 0) fail("vertex index is not a non-negative integer");
          row.weight[k] = values[3 + k];
          row.offset(k) = values[6 + k];
        }
      } else {
        fail("a verts row needs 1 or 9 numbers, found " + std::to_string(values.size()));
      }
      fit.rows.push_back(row);
      continue;
    }
    if (section == Section::Delete && numeric) {
      std::istringstream all(line);
      long long v;
      while (all >> v) fit.delete_verts.push_back(static_cast<int>(v));
      continue;
    }
    section = Section::Header;  // any keyword ends a numeric section
    if (first == "name") tokens >> fit.name;
    else if (first == "obj_file") tokens >> fit.obj_file;
    else if (first == "x_scale" || first == "y_scale" || first == "z_scale") {
      MhcloFitting::AxisScale& s = fit.scale[first[0] - 'x'];
      if (!(tokens >> s.i >> s.j >> s.reference) || s.i < 0 || s.j < 0) fail("expected '" + first + " i j reference'");
      if (!(s.reference > 0)) fail(first + " reference distance must be > 0");
      s.is_given = true;
    }
  }
  if (fit.rows.empty()) throw InvalidInput(name + ": no verts section (not an .mhclo file?)");
  return fit;
}

MatrixX3dR place_mhclo_garment(const MhcloFitting& fit, const MatrixX3dR& V_base) {
  const int nb = static_cast<int>(V_base.rows());
  auto check = [&](int v, const std::string& what) {
    if (v < 0 || v >= nb)
      throw InvalidInput("mhclo " + what + " uses base vertex " + std::to_string(v) + ", the base mesh has " +
                         std::to_string(nb));
  };
  Eigen::Vector3d s = Eigen::Vector3d::Ones();
  for (int axis = 0; axis < 3; ++axis) {
    const MhcloFitting::AxisScale& a = fit.scale[axis];
    if (!a.is_given) continue;
    check(a.i, "scale line");
    check(a.j, "scale line");
    s(axis) = std::abs(V_base(a.i, axis) - V_base(a.j, axis)) / a.reference;
  }
  MatrixX3dR V(static_cast<int>(fit.rows.size()), 3);
  for (std::size_t k = 0; k < fit.rows.size(); ++k) {
    const MhcloFitting::Row& r = fit.rows[k];
    Eigen::RowVector3d p = Eigen::RowVector3d::Zero();
    for (int c = 0; c < 3; ++c) {
      if (r.weight[c] == 0) continue;
      check(r.vertex[c], "row " + std::to_string(k));
      p += r.weight[c] * V_base.row(r.vertex[c]);
    }
    p += r.offset.cwiseProduct(s).transpose();
    V.row(static_cast<int>(k)) = p;
  }
  return V;
}

}  // namespace tryon::io
