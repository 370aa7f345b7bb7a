// tryon._tryon: the native half of the Python package (python/tryon/__init__.py
// is the other). numpy in, numpy out: positions float64 (n, 3), faces int32
// (n, 3). Inputs are read in place when C-contiguous float64 (other layouts
// and dtypes are converted once); arrays returned own their C++ buffers (no
// copy). The work runs with the GIL released, so TBB's threads run; the
// answers are the command line's, computed by the same functions.
#include "tryon/bind/garment_binding.h"
#include "tryon/core/errors.h"
#include "tryon/core/mesh.h"
#include "tryon/core/timing.h"
#include "tryon/io/mesh_io.h"
#include "tryon/motion/bvh.h"
#include "tryon/pipeline/animate.h"
#include "tryon/pipeline/pipeline_config.h"
#include "tryon/reshape/measure.h"
#include "tryon/reshape/shape_model.h"
#include "tryon/rig/bone_heat.h"
#include "tryon/rig/embed_skeleton.h"
#include "tryon/rig/skinning.h"
#include "tryon/spatial/nearest_triangles.h"
#include "tryon/validate/mesh_report.h"
#include "tryon/verify/frame_verifier.h"
#include "tryon/verify/report_io.h"

#include <nlohmann/json.hpp>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <tbb/parallel_for.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace py = pybind11;
using namespace tryon;

namespace {

using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

// ---------------------------------------------------------------- arrays in

std::string shape_of(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t d = 0; d < a.ndim(); ++d) s += (d ? ", " : "") + std::to_string(a.shape(d));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

// An (n, 3) float64 array as rows of positions; non-finite values refused.
MatrixX3dR positions(const py::array& in, const char* what) {
  const DoubleArray a = DoubleArray::ensure(in);
  if (!a || a.ndim() != 2 || a.shape(1) != 3)
    throw InvalidInput(std::string(what) + " must be an array of shape (n, 3) of numbers, got " +
                       (a ? shape_of(a) : std::string("something else")));
  MatrixX3dR V = Eigen::Map<const MatrixX3dR>(a.data(), a.shape(0), 3);
  for (Eigen::Index i = 0; i < V.rows(); ++i)
    if (!V.row(i).allFinite()) throw InvalidInput(std::string(what) + " row " + std::to_string(i) + " is not finite");
  return V;
}

// An (n, 3) integer array of vertex indices (any integer dtype; floats refused).
MatrixX3iR faces(const py::array& in, const char* what) {
  if (in.dtype().kind() != 'i' && in.dtype().kind() != 'u')
    throw InvalidInput(std::string(what) + " must be an integer array, got dtype " +
                       std::string(py::str(in.dtype())));
  const auto a = py::array_t<long long, py::array::c_style | py::array::forcecast>::ensure(in);
  if (!a || a.ndim() != 2 || a.shape(1) != 3)
    throw InvalidInput(std::string(what) + " must be an array of shape (n, 3), got " + shape_of(in));
  MatrixX3iR F(a.shape(0), 3);
  for (py::ssize_t i = 0; i < a.shape(0); ++i)
    for (int c = 0; c < 3; ++c) {
      const long long v = a.at(i, c);
      if (v < 0 || v > std::numeric_limits<int>::max())
        throw InvalidInput(std::string(what) + " row " + std::to_string(i) + " has the vertex index " + std::to_string(v));
      F(i, c) = static_cast<int>(v);
    }
  return F;
}

TriangleMesh mesh_of(const py::array& V, const py::array& F, const std::string& what) {
  TriangleMesh m;
  m.V = positions(V, (what + " V").c_str());
  m.F = faces(F, (what + " F").c_str());
  check_mesh(m, what);
  return m;
}

// ---------------------------------------------------------------- arrays out

// A matrix moved to the heap and handed to numpy, which frees it.
template <typename Matrix>
py::array to_numpy(Matrix&& m) {
  using M = std::decay_t<Matrix>;
  using Scalar = typename M::Scalar;
  auto* owned = new M(std::forward<Matrix>(m));
  py::capsule free_it(owned, [](void* p) { delete static_cast<M*>(p); });
  const auto rows = static_cast<py::ssize_t>(owned->rows()), cols = static_cast<py::ssize_t>(owned->cols());
  return py::array_t<Scalar>({rows, cols}, {static_cast<py::ssize_t>(sizeof(Scalar)) * cols, static_cast<py::ssize_t>(sizeof(Scalar))},
                             owned->data(), free_it);
}

template <typename T>
py::array to_numpy(std::vector<T>&& v) {
  auto* owned = new std::vector<T>(std::move(v));
  py::capsule free_it(owned, [](void* p) { delete static_cast<std::vector<T>*>(p); });
  return py::array_t<T>({static_cast<py::ssize_t>(owned->size())}, {static_cast<py::ssize_t>(sizeof(T))}, owned->data(),
                        free_it);
}

// ---------------------------------------------------------------- verify

verify::VerifyOptions verify_options(bool contact_ok, double clearance) {
  if (!(clearance >= 0 && clearance <= 1))
    throw InvalidInput("clearance must be in [0, 1] metres, got " + std::to_string(clearance));
  verify::VerifyOptions o;
  o.allow_contact = contact_ok;
  o.clearance_threshold = clearance;
  return o;
}

// One frame's verdict, its lists as arrays.
struct VerifyResult {
  verify::FrameReport report;
  double call_ms = 0;  // wall time of the C++ call alone (what Python adds is the rest)

  std::string status() const { return verify::to_string(report.status); }
  py::array inside_vertices() const {
    std::vector<int> v;
    for (const auto& x : report.inside_vertices) v.push_back(x.vertex);
    return to_numpy(std::move(v));
  }
  py::array depths() const {
    std::vector<double> d;
    for (const auto& x : report.inside_vertices) d.push_back(x.depth);
    return to_numpy(std::move(d));
  }
  py::array intersecting_pairs() const {
    Eigen::Matrix<int, Eigen::Dynamic, 2, Eigen::RowMajor> p(static_cast<Eigen::Index>(report.intersecting_pairs.size()), 2);
    for (std::size_t i = 0; i < report.intersecting_pairs.size(); ++i)
      p.row(static_cast<Eigen::Index>(i)) << report.intersecting_pairs[i][0], report.intersecting_pairs[i][1];
    return to_numpy(std::move(p));
  }
  py::object min_clearance() const {
    return report.clearance.is_computed ? py::object(py::float_(report.clearance.min)) : py::object(py::none());
  }
  std::string to_json(const std::string& name, int max_listed) const {
    return verify::frame_report_to_json(report, name, max_listed).dump();
  }
};

class PySequenceVerifier {
 public:
  PySequenceVerifier(const py::array& body_V, const py::array& body_F, const py::array& garment_V,
                     const py::array& garment_F, bool contact_ok, double clearance) {
    const TriangleMesh body = mesh_of(body_V, body_F, "body");
    const TriangleMesh garment = mesh_of(garment_V, garment_F, "garment");
    const verify::VerifyOptions options = verify_options(contact_ok, clearance);
    py::gil_scoped_release released;
    verifier_ = std::make_unique<verify::SequenceVerifier>(body, garment, options);
  }
  VerifyResult verify(const py::array& body_V, const py::array& garment_V) {
    const MatrixX3dR B = positions(body_V, "body V"), G = positions(garment_V, "garment V");
    VerifyResult r;
    py::gil_scoped_release released;
    // One frame at a time per verifier (it keeps the frame's positions): calls
    // from several Python threads on one object wait for each other.
    const std::lock_guard<std::mutex> lock(mutex_);
    const auto t0 = std::chrono::steady_clock::now();
    r.report = verifier_->verify(B, G);
    r.call_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return r;
  }

 private:
  std::unique_ptr<verify::SequenceVerifier> verifier_;
  std::mutex mutex_;
};

// ---------------------------------------------------------------- bind

struct Binding {
  bind::GarmentBinding binding;
  bind::BindReport report;
  MatrixX3iR body_F;

  py::array deform(const py::array& body_V) const {
    const MatrixX3dR B = positions(body_V, "body V");
    MatrixX3dR G;
    {
      py::gil_scoped_release released;
      bind::GarmentDeformer deformer(binding, body_F);
      deformer.deform(B, G);
    }
    return to_numpy(std::move(G));
  }
  py::array offsets() const { return to_numpy(std::vector<int>(binding.offsets)); }
  // One field of every term, in term order.
  template <typename T>
  py::array per_term(T bind::BoundTriangle::*field) const {
    std::vector<T> out;
    out.reserve(binding.terms.size());
    for (const auto& t : binding.terms) out.push_back(t.*field);
    return to_numpy(std::move(out));
  }
  py::array barycentrics() const {
    MatrixX3dR b(static_cast<Eigen::Index>(binding.terms.size()), 3);
    for (std::size_t i = 0; i < binding.terms.size(); ++i)
      b.row(static_cast<Eigen::Index>(i)) << binding.terms[i].l1, binding.terms[i].l2, binding.terms[i].l3;
    return to_numpy(std::move(b));
  }
};

bind::BindOptions bind_options(int m, const std::string& backend, double min_distance, double max_distance,
                               double grid_stride) {
  bind::BindOptions o;
  o.max_triangles = m;
  o.min_distance = min_distance;
  o.max_distance = max_distance;
  o.spatial.backend = spatial::parse_backend(backend);
  o.spatial.grid_stride = grid_stride;
  bind::check_bind_options(o);
  return o;
}

Binding bind_garment(const py::array& body_V, const py::array& body_F, const py::array& garment_V,
                     const py::object& garment_F, int m, const std::string& backend, double min_distance,
                     double max_distance, double grid_stride) {
  const TriangleMesh body = mesh_of(body_V, body_F, "body");
  TriangleMesh garment;
  garment.V = positions(garment_V, "garment V");
  if (!garment_F.is_none()) garment.F = faces(garment_F.cast<py::array>(), "garment F");
  check_mesh(garment, "garment");
  const bind::BindOptions options = bind_options(m, backend, min_distance, max_distance, grid_stride);
  Binding b;
  b.body_F = body.F;
  py::gil_scoped_release released;
  b.binding = bind::bind_garment_to_body(body, garment, options, &b.report);
  return b;
}

// The m nearest faces of every point: (#P, m) faces (-1 past the found ones)
// and distances (inf there), with the index build and query times.
py::tuple nearest_triangles(const std::string& backend, const py::array& V, const py::array& F,
                            const py::array& points, int m, double max_distance, double grid_stride) {
  const TriangleMesh mesh = mesh_of(V, F, "mesh");
  const MatrixX3dR P = positions(points, "points");
  if (m < 1 || m > 1024) throw InvalidInput("m must be in [1, 1024], got " + std::to_string(m));
  if (!(max_distance >= 0)) throw InvalidInput("max_distance must be >= 0 (inf for no limit)");
  spatial::SpatialOptions o;
  o.backend = spatial::parse_backend(backend);
  o.grid_stride = grid_stride;
  if (!(std::isfinite(grid_stride) && grid_stride >= 0)) throw InvalidInput("grid_stride must be finite and >= 0");
  using MatrixXiR = Eigen::Matrix<int, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  using MatrixXdR = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  MatrixXiR faces_out = MatrixXiR::Constant(P.rows(), m, -1);
  MatrixXdR distances = MatrixXdR::Constant(P.rows(), m, std::numeric_limits<double>::infinity());
  double build_ms = 0, query_ms = 0;
  {
    py::gil_scoped_release released;
    const auto index = spatial::make_nearest_triangles(mesh, o);
    build_ms = index->build_ms();
    const auto t0 = std::chrono::steady_clock::now();
    tbb::parallel_for(tbb::blocked_range<Eigen::Index>(0, P.rows(), 256), [&](const tbb::blocked_range<Eigen::Index>& r) {
      std::vector<spatial::TriangleDistance> found;
      for (Eigen::Index i = r.begin(); i < r.end(); ++i) {
        index->query(P.row(i).transpose(), m, max_distance, found);
        for (std::size_t k = 0; k < found.size(); ++k) {
          faces_out(i, static_cast<Eigen::Index>(k)) = found[k].face;
          distances(i, static_cast<Eigen::Index>(k)) = found[k].distance;
        }
      }
    });
    query_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  }
  return py::make_tuple(to_numpy(std::move(faces_out)), to_numpy(std::move(distances)), build_ms, query_ms);
}

// ---------------------------------------------------------------- rig

// A body's rig: our skeleton embedded in it and bone-heat weights (tryon rig).
struct Rig {
  motion::Skeleton skeleton;
  rig::SkinWeights weights;
  double penalty = 0;
  std::vector<std::string> messages;

  py::array positions() const {
    MatrixX3dR P(skeleton.num_joints(), 3);
    for (int j = 0; j < skeleton.num_joints(); ++j) P.row(j) = skeleton.joints[j].position.transpose();
    return to_numpy(std::move(P));
  }
  std::vector<std::string> joint_names() const { return weights.joint_names; }
  std::vector<int> parents() const {
    std::vector<int> p;
    for (const auto& j : skeleton.joints) p.push_back(j.parent);
    return p;
  }
};

Rig rig_body(const py::array& V, const py::array& F, double heat, int max_influences, double min_weight) {
  const TriangleMesh body = mesh_of(V, F, "body");
  rig::BoneHeatOptions o;
  o.heat = heat;
  o.max_influences = max_influences;
  o.min_weight = min_weight;
  Rig r;
  py::gil_scoped_release released;
  rig::EmbedResult e = rig::embed_skeleton(body);
  r.skeleton = std::move(e.skeleton);
  r.penalty = e.penalty;
  r.messages = std::move(e.messages);
  r.weights = rig::bone_heat_weights(body, r.skeleton, o);
  return r;
}

// The body posed by local rotations in degrees (tryon pose --rotate), LBS or DQS.
py::array skin_body(const Rig& rig, const py::array& V, const py::array& F, const py::dict& rotations, bool dqs) {
  const TriangleMesh body = mesh_of(V, F, "body");
  rig::check_body_matches(rig.weights, body, "the body");
  std::vector<Eigen::Quaterniond> q(rig.skeleton.joints.size(), Eigen::Quaterniond::Identity());
  for (const auto& [key, value] : rotations) {
    const std::string name = py::str(key);
    const int j = rig.skeleton.find(name);
    if (j < 0) throw InvalidInput("rotations: no joint '" + name + "' in the skeleton");
    std::vector<double> a;
    try {
      a = value.cast<std::vector<double>>();
    } catch (const py::cast_error&) {
      throw InvalidInput("rotations['" + name + "'] must be three angles in degrees (about x, y, z)");
    }
    if (a.size() != 3 || !std::isfinite(a[0]) || !std::isfinite(a[1]) || !std::isfinite(a[2]))
      throw InvalidInput("rotations['" + name + "'] must be three finite angles in degrees (about x, y, z)");
    q[j] = rig::local_rotation_degrees(Eigen::Vector3d(a[0], a[1], a[2]));
  }
  MatrixX3dR posed(body.num_vertices(), 3);
  {
    py::gil_scoped_release released;
    const auto T = rig::skinning_transforms_from_local(rig.skeleton, q, rig.skeleton.joints[0].position);
    if (dqs) rig::DualQuaternionSkinning(body.V, rig.weights).apply(T, posed);
    else rig::LinearBlendSkinning(body.V, rig.weights).apply(T, posed);
  }
  return to_numpy(std::move(posed));
}

// ---------------------------------------------------------------- reshape

py::dict parameters_dict(const reshape::ParameterVector& p) {
  py::dict d;
  for (int i = 0; i < reshape::kNumParameters; ++i) d[py::str(reshape::parameter_names()[i])] = p[i];
  return d;
}

// The seven parameters from a dict: every one given, nothing else.
reshape::ParameterVector parameters_of(const py::dict& d) {
  reshape::ParameterVector p;
  const auto& names = reshape::parameter_names();
  for (int i = 0; i < reshape::kNumParameters; ++i) {
    if (!d.contains(names[i])) throw InvalidInput("parameters: '" + names[i] + "' is missing (metres)");
    try {
      p[i] = d[py::str(names[i])].cast<double>();
    } catch (const py::cast_error&) {
      throw InvalidInput("parameters: '" + names[i] + "' must be a number (metres)");
    }
  }
  for (const auto& item : d) {
    const std::string key = py::str(item.first);
    if (std::find(names.begin(), names.end(), key) == names.end())
      throw InvalidInput("parameters: unknown key '" + key + "'");
  }
  reshape::check_parameter_values(p);
  return p;
}

// The tape measure on a body of a known template (tryon measure).
py::dict measure_body(const py::array& V, const py::array& F, const std::string& template_name) {
  const TriangleMesh body = mesh_of(V, F, "body");
  std::optional<reshape::MeasureDefinition> def;
  if (template_name.empty()) def = reshape::recognise_template(body.num_vertices(), body.num_faces());
  else def = reshape::builtin_measure_definition(template_name);
  if (!def)
    throw InvalidInput("body: " + std::to_string(body.num_vertices()) + " vertices, " + std::to_string(body.num_faces()) +
                       " triangles: not a known template; give template='makehuman' or 'mannequin'");
  reshape::BodyMeasurements m;
  {
    py::gil_scoped_release released;
    m = reshape::measure_body(body, *def);
  }
  py::dict out;
  out["template"] = def->name;
  out["parameters"] = parameters_dict(m.values);
  py::dict levels;
  levels["floor"] = m.floor_y;
  levels["chest"] = m.chest.y;
  levels["waist"] = m.waist.y;
  levels["hip"] = m.hip.y;
  out["levels"] = levels;
  return out;
}

struct ReshapeModel {
  reshape::ShapeModel model;

  // tryon reshape: the body at `parameters`, with what was measured on it.
  py::dict reshape(const py::dict& parameters, bool force, bool correction, bool self_intersection_check) const {
    const reshape::ParameterVector p = parameters_of(parameters);
    reshape::ReshapeOptions o;
    o.is_forced = force;
    if (!correction) o.correction_iterations = 0;
    o.remove_self_intersections = self_intersection_check;
    reshape::ReshapeResult r;
    {
      py::gil_scoped_release released;
      r = reshape::reshape_body(model, p, o);
    }
    py::dict out;
    out["V"] = to_numpy(std::move(r.body.V));
    out["F"] = to_numpy(std::move(r.body.F));
    out["requested"] = parameters_dict(r.requested);
    out["measured"] = parameters_dict(r.measured);
    out["feasible"] = r.feasibility.is_feasible;
    out["reasons"] = r.feasibility.reasons;
    out["iterations"] = r.iterations;
    out["self_intersections_found"] = r.self_intersections.pairs_found;
    out["self_intersections_remaining"] = r.self_intersections.pairs_remaining;
    return out;
  }
};

}  // namespace

PYBIND11_MODULE(_tryon, m) {
  m.doc() = "tryon's native module; import tryon, not this";
  // pybind11 tries the translators last registered first: the base class first.
  const auto& error = py::register_exception<Error>(m, "Error", PyExc_RuntimeError);
  py::register_exception<InvalidInput>(m, "InvalidInput", error.ptr());
  py::register_exception<IoError>(m, "IoError", error.ptr());

  m.def(
      "read_mesh",
      [](const std::string& path, const std::vector<std::string>& groups, double scale) {
        io::MeshReadOptions o;
        o.groups = groups;
        o.scale = scale;
        TriangleMesh mesh;
        {
          py::gil_scoped_release released;
          mesh = io::read_mesh(path, o);
        }
        return py::make_tuple(to_numpy(std::move(mesh.V)), to_numpy(std::move(mesh.F)));
      },
      py::arg("path"), py::arg("groups") = std::vector<std::string>{}, py::arg("scale") = 1.0);
  m.def(
      "write_mesh",
      [](const std::string& path, const py::array& V, const py::array& F) {
        const TriangleMesh mesh = mesh_of(V, F, path);
        py::gil_scoped_release released;
        io::write_mesh(path, mesh);
      },
      py::arg("path"), py::arg("V"), py::arg("F"));
  m.def(
      "mesh_report_json",
      [](const py::array& V, const py::array& F, bool self_intersections) {
        const TriangleMesh mesh = mesh_of(V, F, "mesh");
        py::gil_scoped_release released;
        return validate::mesh_report_to_json(validate::analyse_mesh(mesh, {self_intersections})).dump();
      },
      py::arg("V"), py::arg("F"), py::arg("self_intersections") = true);

  py::class_<VerifyResult>(m, "VerifyResult")
      .def_property_readonly("status", &VerifyResult::status)
      .def_property_readonly("clean", [](const VerifyResult& r) { return r.report.status == verify::FrameStatus::Clean; })
      .def_property_readonly("reason", [](const VerifyResult& r) { return r.report.reason; })
      .def_property_readonly("inside_vertices", &VerifyResult::inside_vertices)
      .def_property_readonly("depths", &VerifyResult::depths)
      .def_property_readonly("intersecting_pairs", &VerifyResult::intersecting_pairs)
      .def_property_readonly("touching_vertices",
                             [](const VerifyResult& r) { return to_numpy(std::vector<int>(r.report.touching_vertices)); })
      .def_property_readonly("too_close_vertices",
                             [](const VerifyResult& r) { return to_numpy(std::vector<int>(r.report.too_close_vertices)); })
      .def_property_readonly("min_clearance", &VerifyResult::min_clearance)
      .def_property_readonly("body_self_intersecting_pairs",
                             [](const VerifyResult& r) { return r.report.body_self_intersecting_pairs; })
      .def_property_readonly("total_ms", [](const VerifyResult& r) { return r.report.timings.total_ms; })
      .def_property_readonly("call_ms", [](const VerifyResult& r) { return r.call_ms; })
      .def("to_json", &VerifyResult::to_json, py::arg("name") = "frame 0", py::arg("max_listed") = 200)
      .def("__repr__", [](const VerifyResult& r) { return "<tryon.VerifyResult " + r.status() + ">"; });

  m.def(
      "verify",
      [](const py::array& body_V, const py::array& body_F, const py::array& garment_V, const py::array& garment_F,
         bool contact_ok, double clearance) {
        const TriangleMesh body = mesh_of(body_V, body_F, "body");
        const TriangleMesh garment = mesh_of(garment_V, garment_F, "garment");
        const verify::VerifyOptions options = verify_options(contact_ok, clearance);
        VerifyResult r;
        py::gil_scoped_release released;
        const auto t0 = std::chrono::steady_clock::now();
        r.report = verify::verify_frame(body, garment, options);
        r.call_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        return r;
      },
      py::arg("body_V"), py::arg("body_F"), py::arg("garment_V"), py::arg("garment_F"), py::arg("contact_ok") = false,
      py::arg("clearance") = 0.0);

  py::class_<PySequenceVerifier>(m, "SequenceVerifier")
      .def(py::init<const py::array&, const py::array&, const py::array&, const py::array&, bool, double>(),
           py::arg("body_V"), py::arg("body_F"), py::arg("garment_V"), py::arg("garment_F"),
           py::arg("contact_ok") = false, py::arg("clearance") = 0.0)
      .def("verify", &PySequenceVerifier::verify, py::arg("body_V"), py::arg("garment_V"));

  py::class_<Binding>(m, "Binding")
      .def("deform", &Binding::deform, py::arg("body_V"))
      .def_property_readonly("offsets", &Binding::offsets)
      .def_property_readonly("triangles", [](const Binding& b) { return b.per_term(&bind::BoundTriangle::face); })
      .def_property_readonly("weights", [](const Binding& b) { return b.per_term(&bind::BoundTriangle::weight); })
      .def_property_readonly("barycentrics", &Binding::barycentrics)
      .def_property_readonly("normal_offsets", [](const Binding& b) { return b.per_term(&bind::BoundTriangle::d); })
      .def_property_readonly("rest_areas", [](const Binding& b) { return b.per_term(&bind::BoundTriangle::area0); })
      .def_property_readonly("build_ms", [](const Binding& b) { return b.report.build_ms; })
      .def_property_readonly("query_ms", [](const Binding& b) { return b.report.query_ms; })
      .def_property_readonly("fell_back_to_nearest", [](const Binding& b) { return b.report.fell_back_to_nearest; })
      .def_property_readonly("backend", [](const Binding& b) { return spatial::to_string(b.binding.options.spatial.backend); });

  m.def("bind", &bind_garment, py::arg("body_V"), py::arg("body_F"), py::arg("garment_V"),
        py::arg("garment_F") = py::none(), py::arg("m") = 8, py::arg("backend") = "aabb", py::arg("min_distance") = 0.0,
        py::arg("max_distance") = 0.05, py::arg("grid_stride") = 0.0);
  m.def("nearest_triangles", &nearest_triangles, py::arg("backend"), py::arg("V"), py::arg("F"), py::arg("points"),
        py::arg("m") = 8, py::arg("max_distance") = std::numeric_limits<double>::infinity(), py::arg("grid_stride") = 0.0);

  py::class_<Rig>(m, "Rig")
      .def_property_readonly("joint_names", &Rig::joint_names)
      .def_property_readonly("parents", &Rig::parents)
      .def_property_readonly("positions", &Rig::positions)
      .def_property_readonly("joint", [](const Rig& r) { return to_numpy(rig::MatrixXiR(r.weights.joint)); })
      .def_property_readonly("weight", [](const Rig& r) { return to_numpy(rig::MatrixXdR(r.weights.weight)); })
      .def_property_readonly("fallback_vertices",
                             [](const Rig& r) { return to_numpy(std::vector<int>(r.weights.fallback_vertices)); })
      .def_property_readonly("penalty", [](const Rig& r) { return r.penalty; })
      .def_property_readonly("messages", [](const Rig& r) { return r.messages; })
      .def("dense_weights", [](const Rig& r) { return to_numpy(rig::MatrixXdR(rig::dense_weights(r.weights))); });
  m.def("rig", &rig_body, py::arg("V"), py::arg("F"), py::arg("heat") = 1.0, py::arg("max_influences") = 4,
        py::arg("min_weight") = 0.01);
  m.def("skin", &skin_body, py::arg("rig"), py::arg("V"), py::arg("F"), py::arg("rotations") = py::dict(),
        py::arg("dqs") = false);

  py::class_<motion::BvhMotion>(m, "BvhMotion")
      .def_property_readonly("joint_names",
                             [](const motion::BvhMotion& b) {
                               std::vector<std::string> n;
                               for (const auto& j : b.joints) n.push_back(j.name);
                               return n;
                             })
      .def_property_readonly("parents",
                             [](const motion::BvhMotion& b) {
                               std::vector<int> p;
                               for (const auto& j : b.joints) p.push_back(j.parent);
                               return p;
                             })
      .def_property_readonly("offsets",
                             [](const motion::BvhMotion& b) {
                               MatrixX3dR o(static_cast<Eigen::Index>(b.joints.size()), 3);
                               for (std::size_t j = 0; j < b.joints.size(); ++j)
                                 o.row(static_cast<Eigen::Index>(j)) = b.joints[j].offset.transpose();
                               return to_numpy(std::move(o));
                             })
      .def_property_readonly("channels",
                             [](const motion::BvhMotion& b) {
                               std::vector<std::vector<std::string>> c;
                               for (const auto& j : b.joints) {
                                 c.emplace_back();
                                 for (motion::Channel ch : j.channels) c.back().push_back(motion::to_string(ch));
                               }
                               return c;
                             })
      .def_property_readonly("frame_time", [](const motion::BvhMotion& b) { return b.frame_time; })
      .def_property_readonly("num_frames", [](const motion::BvhMotion& b) { return b.num_frames; })
      .def_property_readonly("values", [](const motion::BvhMotion& b) {
        using MatrixXdR = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
        return to_numpy(MatrixXdR(Eigen::Map<const MatrixXdR>(b.values.data(), b.num_frames, b.num_channels)));
      });
  m.def(
      "read_bvh",
      [](const std::string& path) {
        py::gil_scoped_release released;
        return motion::read_bvh(path);
      },
      py::arg("path"));

  m.def("measure", &measure_body, py::arg("V"), py::arg("F"), py::arg("template") = "");
  py::class_<ReshapeModel>(m, "ReshapeModel")
      .def(py::init([](const std::string& path) {
             ReshapeModel r;
             r.model = reshape::read_shape_model(path);
             return r;
           }),
           py::arg("path"))
      .def_property_readonly("template", [](const ReshapeModel& r) { return r.model.shape_template.name; })
      .def_property_readonly("training_bodies", [](const ReshapeModel& r) { return r.model.num_training_bodies; })
      .def("reshape", &ReshapeModel::reshape, py::arg("parameters"), py::arg("force") = false,
           py::arg("correction") = true, py::arg("self_intersection_check") = true);

  m.def(
      "animate_json",
      [](const std::string& config_json, const std::string& out_dir) {
        nlohmann::json j;
        try {
          j = nlohmann::json::parse(config_json);
        } catch (const nlohmann::json::exception& e) {
          throw InvalidInput(std::string("configuration: not JSON: ") + e.what());
        }
        pipeline::PipelineConfig c = pipeline::parse_pipeline_config(j, "configuration");
        pipeline::check_pipeline_inputs(c);
        pipeline::check_pipeline_config(c);
        py::gil_scoped_release released;
        return pipeline::run_animation(c, out_dir).report.dump();
      },
      py::arg("config_json"), py::arg("out_dir"));
}
