// Chu et al.'s linear shape model (docs/reshape.md, "Model").
#include "tryon/reshape/shape_model.h"

#include "tryon/body/population.h"
#include "tryon/core/atomic_file.h"
#include "tryon/core/binary_file.h"
#include "tryon/core/checksum.h"
#include "tryon/core/errors.h"
#include "tryon/core/json_file.h"
#include "tryon/reshape/makehuman_fit.h"
#include "tryon/validate/intersections.h"

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <nlohmann/json.hpp>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>

namespace tryon::reshape {

namespace {

constexpr char kMagic[8] = {'T', 'R', 'Y', 'O', 'N', 'S', 'H', 'M'};
// Version 2 added the feasibility groups (one Gaussian per sex), version 3
// the largest accepted conditional z-score; versions 1 (no groups) and 2
// (no z limit: 0) are still read.
constexpr std::uint32_t kFormatVersion = 3;

TriangleMesh body_of(const ShapeTemplate& t, const MatrixX3dR& V_all) {
  TriangleMesh m;
  m.V.resize(static_cast<Eigen::Index>(t.body_vertices.size()), 3);
  for (std::size_t i = 0; i < t.body_vertices.size(); ++i)
    m.V.row(static_cast<Eigen::Index>(i)) = V_all.row(t.body_vertices[i]);
  m.F = t.F_body;
  return m;
}

// The inverse of body_of: writes the body's vertices back into the full list.
void set_body_vertices(const ShapeTemplate& t, const MatrixX3dR& V_body, MatrixX3dR& V_all) {
  for (std::size_t i = 0; i < t.body_vertices.size(); ++i)
    V_all.row(t.body_vertices[i]) = V_body.row(static_cast<Eigen::Index>(i));
}

// Removes the self-intersections of `body` (docs/reshape.md,
// "Self-intersections"): while the exact test finds intersecting face pairs,
// every vertex of an intersecting face moves inward along its normal by a
// tenth of its mean edge length, then the vertices of those faces and their
// 2-ring get one Laplacian smoothing step (lambda = 1/2). Both shrink the
// convex parts that touch (neighbouring toes, lips) away from each other and
// keep the change local; everything else stays bit-identical. With
// `extra_steps` > 0, that many more steps run on every vertex that was in a
// pair once none is left (a margin: the training shapes get one, so that
// the model's outputs mostly need no repair).
SelfIntersectionRepair remove_body_self_intersections(TriangleMesh& body,
                                                      const validate::SelfIntersectionTopology& topology,
                                                      int max_iterations, int extra_steps = 0) {
  const auto t0 = std::chrono::steady_clock::now();
  SelfIntersectionRepair rep;
  rep.is_checked = true;
  std::vector<std::array<int, 2>> pairs = validate::self_intersecting_face_pairs(body, topology);
  rep.pairs_found = static_cast<int>(pairs.size());
  if (!pairs.empty()) {
    const int nv = body.num_vertices(), nf = body.num_faces();
    const std::vector<int>& ring_start = topology.ring_start();
    const std::vector<int>& ring = topology.ring();
    const MatrixX3dR V0 = body.V;
    MatrixX3dR normals(nv, 3);
    std::vector<char> ever_in_pair(static_cast<std::size_t>(nv), 0);
    while (rep.iterations < max_iterations) {
      std::vector<char> in_pair(static_cast<std::size_t>(nv), 0), in_region(static_cast<std::size_t>(nv), 0);
      if (pairs.empty()) {
        if (extra_steps == 0) break;
        --extra_steps;
        in_pair = ever_in_pair;
      }
      ++rep.iterations;
      for (const auto& fg : pairs)
        for (const int f : fg)
          for (int k = 0; k < 3; ++k) in_pair[body.F(f, k)] = ever_in_pair[body.F(f, k)] = 1;
      in_region = in_pair;
      for (int step = 0; step < 2; ++step) {
        const std::vector<char> before = in_region;
        for (int v = 0; v < nv; ++v)
          if (before[v])
            for (int i = ring_start[v]; i < ring_start[v + 1]; ++i) in_region[ring[i]] = 1;
      }
      // Area-weighted vertex normals (outward: the body is outward oriented).
      normals.setZero();
      for (int f = 0; f < nf; ++f) {
        const int a = body.F(f, 0), b = body.F(f, 1), c = body.F(f, 2);
        if (!in_pair[a] && !in_pair[b] && !in_pair[c]) continue;
        const Eigen::RowVector3d n = (body.V.row(b) - body.V.row(a)).cross(body.V.row(c) - body.V.row(a));
        normals.row(a) += n;
        normals.row(b) += n;
        normals.row(c) += n;
      }
      for (int v = 0; v < nv; ++v) {
        if (!in_pair[v]) continue;
        const double len = normals.row(v).norm();
        double edge = 0;
        for (int i = ring_start[v]; i < ring_start[v + 1]; ++i) edge += (body.V.row(ring[i]) - body.V.row(v)).norm();
        edge /= static_cast<double>(std::max(1, ring_start[v + 1] - ring_start[v]));
        if (len > 0) body.V.row(v) -= (0.1 * edge / len) * normals.row(v);
      }
      const MatrixX3dR pushed = body.V;
      for (int v = 0; v < nv; ++v) {
        if (!in_region[v] || ring_start[v + 1] == ring_start[v]) continue;
        Eigen::RowVector3d centroid = Eigen::RowVector3d::Zero();
        for (int i = ring_start[v]; i < ring_start[v + 1]; ++i) centroid += pushed.row(ring[i]);
        centroid /= static_cast<double>(ring_start[v + 1] - ring_start[v]);
        body.V.row(v) = pushed.row(v) + 0.5 * (centroid - pushed.row(v));
      }
      // Only faces with a moved vertex can have gained or lost a pair, and
      // every pair had a moved face: the pairs of the moved faces are all.
      std::vector<int> moved_faces;
      for (int f = 0; f < nf; ++f)
        if (in_region[body.F(f, 0)] || in_region[body.F(f, 1)] || in_region[body.F(f, 2)]) moved_faces.push_back(f);
      pairs = validate::self_intersecting_face_pairs(body, topology, moved_faces);
    }
    rep.pairs_remaining = static_cast<int>(pairs.size());
    for (int v = 0; v < nv; ++v) {
      const double d = (body.V.row(v) - V0.row(v)).norm();
      if (d > 0) ++rep.vertices_moved;
      rep.max_displacement = std::max(rep.max_displacement, d);
    }
  }
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return rep;
}

// --- binary writer / reader (little-endian hosts; the format is little-endian) ---
// The model's own fields on the shared binary layout (core/binary_file.h):
// strings with a uint64 length, matrices as int64 rows and columns then the
// elements row by row.
void put_string(BinaryFileWriter& w, const std::string& s) {
  w.put<std::uint64_t>(s.size());
  w.put_bytes(s.data(), s.size());
}

template <class Derived>
void put_matrix(BinaryFileWriter& w, const Eigen::DenseBase<Derived>& m) {
  w.put<std::int64_t>(m.rows());
  w.put<std::int64_t>(m.cols());
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index j = 0; j < m.cols(); ++j) w.put(m(i, j));
}

std::string get_string(BinaryFileReader& r, const char* what) {
  const auto n = r.get<std::uint64_t>(what);
  if (n > r.remaining()) throw InvalidInput(r.name() + ": truncated shape model file (reading " + what + ")");
  std::string s(static_cast<std::size_t>(n), '\0');
  r.get_bytes(s.data(), s.size(), what);
  return s;
}

template <class M>
M get_matrix(BinaryFileReader& r, const char* what, Eigen::Index rows = -1, Eigen::Index cols = -1) {
  const auto nr = r.get<std::int64_t>(what), nc = r.get<std::int64_t>(what);
  if (nr < 0 || nc < 0 || (rows >= 0 && nr != rows) || (cols >= 0 && nc != cols))
    throw InvalidInput(r.name() + ": the " + what + " is an array of unexpected size " + std::to_string(nr) + " x " +
                       std::to_string(nc));
  // nr * nc may overflow: the element count is compared with what is left by division.
  const std::uint64_t left = r.remaining() / sizeof(typename M::Scalar);
  if (nc > 0 && static_cast<std::uint64_t>(nr) > left / static_cast<std::uint64_t>(nc))
    throw InvalidInput(r.name() + ": truncated shape model file (the " + what + ", " + std::to_string(nr) + " x " +
                       std::to_string(nc) + ", does not fit in the rest of the file)");
  M m(nr, nc);
  for (Eigen::Index i = 0; i < nr; ++i)
    for (Eigen::Index j = 0; j < nc; ++j) m(i, j) = r.get<typename M::Scalar>(what);
  return m;
}

void finish_model(ShapeModel& m) {
  m.prediction = m.basis * m.coefficient_map;
  m.measurer = std::make_shared<BodyMeasurer>(m.definition, m.shape_template.F_body);
  m.body_topology = std::make_shared<const validate::SelfIntersectionTopology>(
      m.shape_template.F_body, static_cast<int>(m.shape_template.body_vertices.size()));
}

}  // namespace

std::uint64_t ShapeTemplate::fingerprint() const {
  std::uint64_t h = fnv1a64_bytes(&num_vertices, sizeof num_vertices);
  h = fnv1a64_bytes(body_vertices.data(), body_vertices.size() * sizeof(int), h);
  const std::int64_t rows = F_body.rows();
  h = fnv1a64_bytes(&rows, sizeof rows, h);
  return fnv1a64_bytes(F_body.data(), static_cast<std::size_t>(F_body.size()) * sizeof(int), h);
}

ShapeTemplate makehuman_template(const MakehumanData& data) {
  ShapeTemplate t;
  t.name = "makehuman";
  t.num_vertices = static_cast<int>(data.V_base.rows());
  t.body_vertices = data.body_vertices;
  t.F_body = data.F_body;
  return t;
}

ShapeTemplate mannequin_template() {
  const body::Mannequin m = body::generate_mannequin(body::default_body_parameters());
  ShapeTemplate t;
  t.name = "mannequin";
  t.num_vertices = m.mesh.num_vertices();
  t.body_vertices.resize(static_cast<std::size_t>(t.num_vertices));
  for (int i = 0; i < t.num_vertices; ++i) t.body_vertices[static_cast<std::size_t>(i)] = i;
  t.F_body = m.mesh.F;
  return t;
}

namespace {

// A fitted MakeHuman body within this of every survey value counts as reached.
constexpr double kFitReached = 0.002;

std::vector<std::pair<std::string, double>> shape_sources(const MakehumanShape& s) {
  std::vector<std::pair<std::string, double>> src = {
      {"gender", s.gender}, {"age", s.age},     {"muscle", s.muscle}, {"weight", s.weight},
      {"height", s.height}, {"proportions", s.proportions}, {"african", s.african}, {"asian", s.asian},
      {"caucasian", s.caucasian}};
  for (const auto& [name, v] : s.measures) src.emplace_back("measure-" + name, v);
  return src;
}

// The feasibility model of the bodies marked in_feasibility (all when unmarked).
FeasibilityModel fit_training_feasibility(const TrainingSet& t, const FeasibilityOptions& options) {
  if (t.in_feasibility.empty()) return fit_feasibility(t.parameters, options, t.groups);
  if (t.in_feasibility.size() != static_cast<std::size_t>(t.parameters.cols()))
    throw InvalidInput("training set: in_feasibility has another length than the bodies");
  std::vector<Eigen::Index> kept;
  for (std::size_t j = 0; j < t.in_feasibility.size(); ++j)
    if (t.in_feasibility[j]) kept.push_back(static_cast<Eigen::Index>(j));
  Eigen::MatrixXd P(kNumParameters, static_cast<Eigen::Index>(kept.size()));
  std::vector<std::string> groups;
  for (std::size_t k = 0; k < kept.size(); ++k) {
    P.col(static_cast<Eigen::Index>(k)) = t.parameters.col(kept[k]);
    if (!t.groups.empty()) groups.push_back(t.groups[static_cast<std::size_t>(kept[k])]);
  }
  return fit_feasibility(P, options, groups);
}

}  // namespace

TrainingSet makehuman_training_set(const MakehumanData& data, int count, std::uint64_t seed,
                                   MakehumanPopulation population) {
  TrainingSet t;
  t.shape_template = makehuman_template(data);
  t.definition = builtin_measure_definition("makehuman");
  const BodyMeasurer measurer(t.definition, t.shape_template.F_body);
  std::vector<MakehumanShape> shapes;
  if (population == MakehumanPopulation::anthropometric) {
    // Adults of the survey law, each with the MakeHuman body fitted to its
    // measurements; one feasibility Gaussian per sex (docs/reshape.md).
    for (const AnthropometricMakehumanShape& a : sample_anthropometric_makehuman_shapes(data, measurer, count, seed)) {
      std::vector<std::pair<std::string, double>> src = shape_sources(a.fit.shape);
      for (int i = 0; i < kNumParameters; ++i) src.emplace_back("survey_" + parameter_names()[i], a.fit.target[i]);
      src.emplace_back("fit_max_error", a.fit.max_error);
      t.sources.push_back(std::move(src));
      t.groups.push_back(a.is_male ? "male" : "female");
      t.in_feasibility.push_back(a.fit.max_error <= kFitReached);
      shapes.push_back(a.fit.shape);
    }
    // Calibrated on held-out survey people (docs/reshape.md, "Feasibility"):
    // a wider range margin and a 20% higher distance threshold accept 99% of
    // them; the limit of 3.4 conditional sd on each value refuses the
    // single-value mistakes the wider threshold would let through.
    t.feasibility_options.range_margin = 0.15;
    t.feasibility_options.threshold_scale = 1.2;
    t.feasibility_options.max_conditional_z = 3.4;
  } else {
    // MakeHuman's slider sampling; no feasibility groups: its sex is a blend
    // slider and one pooled Gaussian does better there (docs/reshape.md).
    shapes = sample_makehuman_shapes(count, seed);
    for (const MakehumanShape& s : shapes) t.sources.push_back(shape_sources(s));
  }
  t.shapes.resize(3 * t.shape_template.num_vertices, count);
  t.parameters.resize(kNumParameters, count);
  // MakeHuman's targets press neighbouring toes (and sometimes lips) into
  // each other on some bodies; the training shapes are separated first
  // (docs/reshape.md, "Self-intersections"), so that the model's outputs
  // mostly need no separation of their own.
  const validate::SelfIntersectionTopology topology(t.shape_template.F_body,
                                                   static_cast<int>(t.shape_template.body_vertices.size()));
  tbb::parallel_for(0, count, [&](int j) {
    MatrixX3dR V = makehuman_vertices(data, shapes[static_cast<std::size_t>(j)]);
    TriangleMesh body = body_of(t.shape_template, V);
    remove_body_self_intersections(body, topology, 60, 2);
    set_body_vertices(t.shape_template, body.V, V);
    t.shapes.col(j) = Eigen::Map<const Eigen::VectorXd>(V.data(), V.size());
    t.parameters.col(j) = measurer.measure_values(body.V);
  });
  return t;
}

TrainingSet mannequin_training_set(int count, std::uint64_t seed) {
  const std::vector<body::PopulationMember> members = body::sample_population(count, seed);
  TrainingSet t;
  t.shape_template = mannequin_template();
  t.definition = builtin_measure_definition("mannequin");
  const BodyMeasurer measurer(t.definition, t.shape_template.F_body);
  t.shapes.resize(3 * t.shape_template.num_vertices, count);
  t.parameters.resize(kNumParameters, count);
  for (const body::PopulationMember& m : members) {
    std::vector<std::pair<std::string, double>> src;
    const ParameterVector g = to_vector(m.parameters);
    for (int i = 0; i < kNumParameters; ++i) src.emplace_back("generator_" + parameter_names()[i], g[i]);
    src.emplace_back("seed", static_cast<double>(m.seed));
    src.emplace_back("male", m.is_male ? 1.0 : 0.0);
    t.sources.push_back(std::move(src));
    t.groups.push_back(m.is_male ? "male" : "female");
  }
  // The limit of 3.4 conditional sd on each value, as for the anthropometric
  // MakeHuman population: on held-out mannequins it refuses more one-value
  // changes (set B 95.1% -> 96.6%) and accepts as many (99.0%); docs/reshape.md.
  t.feasibility_options.max_conditional_z = 3.4;
  tbb::parallel_for(0, count, [&](int j) {
    body::MannequinOptions o;
    o.seed = members[static_cast<std::size_t>(j)].seed;
    const body::Mannequin m = body::generate_mannequin(members[static_cast<std::size_t>(j)].parameters, o);
    TRYON_ASSERT(m.mesh.F == t.shape_template.F_body, "every mannequin of one face count has the same faces");
    t.shapes.col(j) = Eigen::Map<const Eigen::VectorXd>(m.mesh.V.data(), m.mesh.V.size());
    t.parameters.col(j) = measurer.measure_values(m.mesh.V);
  });
  return t;
}

ShapeModel fit_shape_model(const TrainingSet& t, const ShapeModelOptions& o) {
  const Eigen::Index m = t.shapes.cols(), d = t.shapes.rows();
  if (m < 10) throw InvalidInput("a shape model needs at least 10 training bodies, got " + std::to_string(m));
  if (d != 3 * t.shape_template.num_vertices || t.parameters.cols() != m || t.parameters.rows() != kNumParameters)
    throw InvalidInput("training set: shapes, parameters and template sizes disagree");
  if (!(o.variance_kept > 0 && o.variance_kept <= 1) || o.max_components < 1)
    throw InvalidInput("shape model options: variance_kept in (0, 1], max_components >= 1");
  ShapeModel model;
  model.shape_template = t.shape_template;
  model.definition = t.definition;
  model.num_training_bodies = static_cast<int>(m);
  model.mean = t.shapes.rowwise().mean();
  const Eigen::MatrixXd Xc = t.shapes.colwise() - model.mean;

  // PCA through the m x m Gram matrix (m << 3n): Xc^T Xc = W L W^T, then the
  // principal directions are U = Xc W L^-1/2 and the coefficients C = U^T Xc = L^1/2 W^T.
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(m, m);
  G.selfadjointView<Eigen::Lower>().rankUpdate(Xc.transpose());
  G = G.selfadjointView<Eigen::Lower>();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(G);
  if (eig.info() != Eigen::Success) throw SolverError("shape model: eigen decomposition of the Gram matrix failed");
  const Eigen::VectorXd lambda = eig.eigenvalues().reverse().cwiseMax(0.0);
  const Eigen::MatrixXd W = eig.eigenvectors().rowwise().reverse();
  const double total = lambda.sum();
  if (!(total > 0)) throw InvalidInput("training shapes are all identical");
  int k = 0;
  double kept = 0;
  while (k < std::min<Eigen::Index>(o.max_components, m - 1) && kept < o.variance_kept * total &&
         lambda[k] > 1e-12 * total)
    kept += lambda[k++];
  model.basis.resize(d, k);
  model.variances.resize(k);
  Eigen::MatrixXd C(k, m);
  for (int i = 0; i < k; ++i) {
    const double s = std::sqrt(lambda[i]);
    model.basis.col(i) = Xc * W.col(i) / s;
    model.variances[i] = lambda[i] / static_cast<double>(m - 1);
    C.row(i) = s * W.col(i).transpose();
  }

  // Least squares c = A [p; 1] (Chu et al. eq. 3), on standardised parameters
  // for conditioning, then rewritten for raw parameters in metres.
  const ParameterVector mu = t.parameters.rowwise().mean();
  const ParameterVector sd = ((t.parameters.colwise() - mu).rowwise().squaredNorm() / static_cast<double>(m - 1))
                                 .cwiseSqrt();
  if (sd.minCoeff() <= 0) throw InvalidInput("a training parameter does not vary");
  Eigen::MatrixXd Q(m, kNumParameters + 1);
  Q.leftCols(kNumParameters) = ((t.parameters.colwise() - mu).array().colwise() / sd.array()).transpose();
  Q.col(kNumParameters).setOnes();
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(Q);
  if (qr.rank() < kNumParameters + 1) throw InvalidInput("the training parameters are linearly dependent");
  const Eigen::MatrixXd Az = qr.solve(C.transpose()).transpose();  // k x 8
  model.coefficient_map.resize(k, kNumParameters + 1);
  model.coefficient_map.leftCols(kNumParameters) = Az.leftCols(kNumParameters) * sd.cwiseInverse().asDiagonal();
  model.coefficient_map.col(kNumParameters) =
      Az.col(kNumParameters) - model.coefficient_map.leftCols(kNumParameters) * mu;

  model.feasibility = fit_training_feasibility(t, o.feasibility.value_or(t.feasibility_options));
  finish_model(model);
  return model;
}

MatrixX3dR predict_vertices(const ShapeModel& model, const ParameterVector& p) {
  // Written in place (x0 y0 z0 x1 ... is the row-major vertex list): no
  // temporary column and no copy of it.
  MatrixX3dR V(model.mean.size() / 3, 3);
  Eigen::Map<Eigen::VectorXd> x(V.data(), V.size());
  x.noalias() = model.prediction.leftCols(kNumParameters) * p;
  x += model.mean + model.prediction.col(kNumParameters);
  return V;
}

void write_shape_model(const std::filesystem::path& path, const ShapeModel& m) {
  BinaryFileWriter w(kMagic, kFormatVersion);
  w.put(m.shape_template.fingerprint());
  put_string(w, m.shape_template.name);
  w.put<std::int32_t>(m.shape_template.num_vertices);
  put_matrix(w, Eigen::Map<const Eigen::VectorXi>(m.shape_template.body_vertices.data(),
                                                  static_cast<Eigen::Index>(m.shape_template.body_vertices.size())));
  put_matrix(w, m.shape_template.F_body);
  put_string(w, m.definition.source_json);
  w.put<std::int32_t>(m.num_training_bodies);
  put_matrix(w, m.mean);
  put_matrix(w, m.basis);
  put_matrix(w, m.variances);
  put_matrix(w, m.coefficient_map);
  put_matrix(w, m.feasibility.mean);
  put_matrix(w, m.feasibility.covariance_inverse);
  put_matrix(w, m.feasibility.min);
  put_matrix(w, m.feasibility.max);
  w.put(m.feasibility.threshold);
  w.put<std::uint64_t>(m.feasibility.groups.size());
  for (const FeasibilityGroup& g : m.feasibility.groups) {
    put_string(w, g.name);
    put_matrix(w, g.mean);
    put_matrix(w, g.covariance_inverse);
    w.put(g.threshold);
  }
  w.put(m.feasibility.max_conditional_z);
  w.write(path);
}

ShapeModel read_shape_model(const std::filesystem::path& path) {
  return parse_shape_model(read_file_to_string(path), path.string());
}

ShapeModel parse_shape_model(const std::string& in, const std::string& file) {
  if (in.size() < sizeof kMagic || std::memcmp(in.data(), kMagic, sizeof kMagic) != 0)
    throw InvalidInput(file + ": not a tryon shape model (train one with tryon train-model)");
  BinaryFileReader b(in, file, kMagic, 1, kFormatVersion, "shape model");
  const std::uint32_t version = b.version();
  ShapeModel m;
  const auto fingerprint = b.get<std::uint64_t>("template fingerprint");
  m.shape_template.name = get_string(b, "template name");
  m.shape_template.num_vertices = b.get<std::int32_t>("template vertex count");
  const Eigen::VectorXi bv = get_matrix<Eigen::MatrixXi>(b, "template body vertices", -1, 1);
  m.shape_template.body_vertices.assign(bv.data(), bv.data() + bv.size());
  m.shape_template.F_body = get_matrix<Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>>(b, "template faces", -1, 3);
  if (m.shape_template.fingerprint() != fingerprint)
    throw InvalidInput(file + ": the template stored in the model does not match its fingerprint");
  m.definition = parse_measure_definition(get_string(b, "measure definition"), file + " (measure definition)");
  m.num_training_bodies = b.get<std::int32_t>("training body count");
  const Eigen::Index d = 3 * static_cast<Eigen::Index>(m.shape_template.num_vertices);
  m.mean = get_matrix<Eigen::MatrixXd>(b, "mean shape", d, 1);
  m.basis = get_matrix<Eigen::MatrixXd>(b, "PCA basis", d, -1);
  const Eigen::Index k = m.basis.cols();
  m.variances = get_matrix<Eigen::MatrixXd>(b, "PCA variances", k, 1);
  m.coefficient_map = get_matrix<Eigen::MatrixXd>(b, "parameter-to-coefficient map", k, kNumParameters + 1);
  m.feasibility.mean = get_matrix<Eigen::MatrixXd>(b, "feasibility mean", kNumParameters, 1);
  m.feasibility.covariance_inverse =
      get_matrix<Eigen::MatrixXd>(b, "feasibility covariance", kNumParameters, kNumParameters);
  m.feasibility.min = get_matrix<Eigen::MatrixXd>(b, "feasibility minimum", kNumParameters, 1);
  m.feasibility.max = get_matrix<Eigen::MatrixXd>(b, "feasibility maximum", kNumParameters, 1);
  m.feasibility.threshold = b.get<double>("feasibility threshold");
  if (version >= 2) {
    const auto groups = b.get<std::uint64_t>("feasibility group count");
    if (groups > 16) throw InvalidInput(file + ": " + std::to_string(groups) + " feasibility groups (damaged file)");
    for (std::uint64_t g = 0; g < groups; ++g) {
      FeasibilityGroup fg;
      fg.name = get_string(b, "feasibility group name");
      fg.mean = get_matrix<Eigen::MatrixXd>(b, "feasibility group mean", kNumParameters, 1);
      fg.covariance_inverse =
          get_matrix<Eigen::MatrixXd>(b, "feasibility group covariance", kNumParameters, kNumParameters);
      fg.threshold = b.get<double>("feasibility group threshold");
      m.feasibility.groups.push_back(std::move(fg));
    }
  }
  if (version >= 3) m.feasibility.max_conditional_z = b.get<double>("largest conditional z-score");
  b.expect_end();
  // A checksum proves the bytes are those written, not that the writer was
  // sane: every stored number must be finite.
  auto require_finite = [&](const auto& a, const char* what) {
    if (!a.allFinite()) throw InvalidInput(file + ": the " + std::string(what) + " holds a non-finite number");
  };
  require_finite(m.mean, "mean shape");
  require_finite(m.basis, "PCA basis");
  require_finite(m.variances, "PCA variances");
  require_finite(m.coefficient_map, "parameter-to-coefficient map");
  require_finite(m.feasibility.mean, "feasibility mean");
  require_finite(m.feasibility.covariance_inverse, "feasibility covariance");
  require_finite(m.feasibility.min, "feasibility minimum");
  require_finite(m.feasibility.max, "feasibility maximum");
  if (!std::isfinite(m.feasibility.threshold)) throw InvalidInput(file + ": the feasibility threshold is not finite");
  if (!(m.feasibility.max_conditional_z >= 0) || !std::isfinite(m.feasibility.max_conditional_z))
    throw InvalidInput(file + ": the feasibility z limit is not a finite number >= 0");
  for (const FeasibilityGroup& g : m.feasibility.groups)
    if (!g.mean.allFinite() || !g.covariance_inverse.allFinite() || !std::isfinite(g.threshold))
      throw InvalidInput(file + ": feasibility group '" + g.name + "' holds a non-finite number");
  for (int v : m.shape_template.body_vertices)
    if (v < 0 || v >= m.shape_template.num_vertices) throw InvalidInput(file + ": body vertex index out of range");
  if (m.definition.num_vertices != static_cast<int>(m.shape_template.body_vertices.size()))
    throw InvalidInput(file + ": the measure definition is for another vertex count than the model's body");
  finish_model(m);
  return m;
}

void check_model_template(const ShapeModel& model, const ShapeTemplate& t) {
  if (model.shape_template.fingerprint() != t.fingerprint())
    throw InvalidInput("the shape model is of template \"" + model.shape_template.name + "\" (" +
                       std::to_string(model.shape_template.num_vertices) + " vertices), not of template \"" + t.name +
                       "\" (" + std::to_string(t.num_vertices) + " vertices)");
}

ReshapeResult reshape_body(const ShapeModel& model, const ParameterVector& requested, const ReshapeOptions& o) {
  check_parameter_values(requested);
  if (o.correction_iterations < 0 || o.correction_iterations > 100 || !(o.tolerance > 0) ||
      o.max_repair_iterations < 1 || o.max_repair_iterations > 200)
    throw InvalidInput("reshape options: correction_iterations in [0, 100], tolerance > 0, "
                       "max_repair_iterations in [1, 200]");
  ReshapeResult r;
  r.requested = requested;
  r.feasibility = check_feasibility(model.feasibility, requested);
  if (!r.feasibility.is_feasible && !o.is_forced) {
    std::string why;
    for (const std::string& s : r.feasibility.reasons) why += "\n  " + s;
    throw InvalidInput("the requested body is not reasonable (use --force to reshape anyway):" + why);
  }
  // Correction: the model maps p to a body whose measurements are close to
  // p, with a Jacobian close to identity, so p_in <- p_in + (p - m(p_in)) is
  // a quasi-Newton iteration on the input.
  ParameterVector p_in = requested;
  r.V_all = predict_vertices(model, p_in);
  r.measured = model.measurer->measure_values(body_of(model.shape_template, r.V_all).V);
  ParameterVector best_in = p_in;
  double best = (r.measured - requested).cwiseAbs().maxCoeff();
  for (int it = 0; it < o.correction_iterations && best > o.tolerance; ++it) {
    p_in = best_in + (requested - r.measured);
    const MatrixX3dR V = predict_vertices(model, p_in);
    const ParameterVector mv = model.measurer->measure_values(body_of(model.shape_template, V).V);
    ++r.iterations;
    const double err = (mv - requested).cwiseAbs().maxCoeff();
    if (err >= best) break;  // no longer improving (a measurement rule switched branch)
    best = err;
    best_in = p_in;
    r.V_all = V;
    r.measured = mv;
  }
  r.body = body_of(model.shape_template, r.V_all);
  if (o.remove_self_intersections) {
    r.self_intersections = remove_body_self_intersections(r.body, *model.body_topology, o.max_repair_iterations);
    if (r.self_intersections.vertices_moved > 0) {
      set_body_vertices(model.shape_template, r.body.V, r.V_all);
      r.measured = model.measurer->measure_values(r.body.V);  // what the repaired body measures
    }
    if (r.self_intersections.pairs_remaining > 0 && r.feasibility.is_feasible)
      throw SolverError("reshape: " + std::to_string(r.self_intersections.pairs_remaining) +
                        " self-intersecting face pairs remain after " +
                        std::to_string(r.self_intersections.iterations) + " separation steps");
  }
  // Stand on the floor (the linear model leaves the soles within a millimetre of it).
  const double floor_y = r.body.V.col(1).minCoeff();
  r.V_all.col(1).array() -= floor_y;
  r.body.V.col(1).array() -= floor_y;
  return r;
}

ParameterVector read_parameters_json(const std::filesystem::path& path) {
  const std::string text = read_file_to_string(path);
  nlohmann::json j = parse_json_text(text, path.string());
  if (j.is_object() && j.contains("parameters") && j.at("parameters").is_object()) j = j.at("parameters");
  if (!j.is_object()) throw InvalidInput(path.string() + ": expected an object with the seven parameters");
  ParameterVector p;
  for (int i = 0; i < kNumParameters; ++i) {
    const std::string& key = parameter_names()[i];
    if (!j.contains(key)) throw InvalidInput(path.string() + ": missing parameter \"" + key + "\"");
    const auto& v = j.at(key);
    if (!v.is_number()) throw InvalidInput(path.string() + ": parameter \"" + key + "\" is not a number");
    p[i] = v.get<double>();
  }
  for (const auto& [key, value] : j.items())
    if (std::find(parameter_names().begin(), parameter_names().end(), key) == parameter_names().end())
      throw InvalidInput(path.string() + ": unknown key \"" + key + "\" (expected height, shoulder_width, chest_girth, "
                         "waist_girth, hip_girth, arm_length, leg_length)");
  return p;
}

}  // namespace tryon::reshape
