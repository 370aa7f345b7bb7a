// The linear shape model: accuracy on held-out bodies, topology of the
// output, the model file, bad input, determinism.
#include "reshape/reshape_fixtures.h"

#include "tryon/core/atomic_file.h"
#include "tryon/core/checksum.h"
#include "tryon/core/errors.h"
#include "tryon/io/mhclo.h"
#include "tryon/validate/intersections.h"
#include "validate/fixtures.h"

#include <tbb/global_control.h>

#include <fstream>

using namespace tryon;
using namespace tryon::reshape;

TEST_CASE("MakeHuman shape model: accuracy on held-out bodies and topology of the output", "[reshape][model]") {
  SECTION("held-out bodies: measured values match the request") {
    TRYON_REQUIRE_MAKEHUMAN(data);
    const ShapeModel& model = test::small_makehuman_model();
    const TrainingSet& held_out = test::makehuman_held_out();
    REQUIRE(model.num_training_bodies == 60);
    REQUIRE(model.shape_template.num_vertices == 19158);
    double worst_linear = 0, worst = 0;
    int pairs_found = 0;
    for (int j = 0; j < held_out.parameters.cols(); ++j) {
      const ParameterVector p = held_out.parameters.col(j);
      ReshapeOptions linear;
      linear.correction_iterations = 0;
      linear.is_forced = true;  // a 60-body model's feasibility region is narrow
      const ReshapeResult r0 = reshape_body(model, p, linear);
      ReshapeOptions corrected;
      corrected.is_forced = true;
      const ReshapeResult r = reshape_body(model, p, corrected);
      // Every output is free of self-intersections (the exact test, run again
      // here), whatever MakeHuman's own combination of targets would give.
      REQUIRE(r.self_intersections.is_checked);
      REQUIRE(r.self_intersections.pairs_remaining == 0);
      REQUIRE(validate::self_intersecting_face_pairs(r.body).empty());
      REQUIRE(validate::self_intersecting_face_pairs(r0.body).empty());
      pairs_found += r.self_intersections.pairs_found;
      // The repair is local: millimetres, and the measured values do not move.
      REQUIRE(r.self_intersections.max_displacement < 0.005);
      ReshapeOptions unrepaired = corrected;
      unrepaired.remove_self_intersections = false;
      const ReshapeResult ru = reshape_body(model, p, unrepaired);
      REQUIRE_FALSE(ru.self_intersections.is_checked);
      REQUIRE((ru.measured - r.measured).cwiseAbs().maxCoeff() < 1e-4);
      worst_linear = std::max(worst_linear, (r0.measured - p).cwiseAbs().maxCoeff());
      worst = std::max(worst, (r.measured - p).cwiseAbs().maxCoeff());
      // The model reproduces the held-out body itself, not just its numbers.
      const Eigen::VectorXd x = held_out.shapes.col(j);
      const MatrixX3dR V_true = Eigen::Map<const MatrixX3dR>(x.data(), x.size() / 3, 3);
      const double rms = std::sqrt((r0.V_all - V_true).rowwise().squaredNorm().mean());
      REQUIRE(rms < 0.02);
    }
    // The linear model alone is within centimetres, the correction within a millimetre.
    REQUIRE(worst_linear < 0.05);
    REQUIRE(worst < 1e-3);
    REQUIRE(worst < worst_linear);
    // The sweep had something to repair (MakeHuman's toes and faces touch).
    REQUIRE(pairs_found > 0);
  }
  SECTION("same faces, closed, genus 0, free of self-intersections") {
    TRYON_REQUIRE_MAKEHUMAN(data);
    const ShapeModel& model = test::small_makehuman_model();
    const ParameterVector p = model.feasibility.mean;
    const ReshapeResult r = reshape_body(model, p);
    REQUIRE(r.feasibility.is_feasible);
    REQUIRE(r.body.F == data.F_body);
    REQUIRE(r.V_all.rows() == 19158);
    REQUIRE(r.body.V.col(1).minCoeff() == Approx(0.0).margin(1e-12));
    const validate::MeshReport rep = validate::analyse_mesh(r.body);
    REQUIRE(rep.components.size() == 1);
    REQUIRE(rep.is_closed());
    REQUIRE(rep.is_outward());
    REQUIRE(rep.genus() == 0);
    REQUIRE(rep.degenerate_faces.empty());
    // The output is free of self-intersections (separated if it had any;
    // the training shapes were separated, so at the mean there is usually
    // nothing left to do).
    REQUIRE(r.self_intersections.is_checked);
    REQUIRE(r.self_intersections.pairs_remaining == 0);
    REQUIRE(rep.self_intersections.empty());
    const double h = r.measured[0];
    // The full vertex list places MakeHuman garments (helpers moved with the skin).
    const auto mhclo = test::find_data("makehuman/clothes/male_casualsuit01/male_casualsuit01.mhclo");
    if (mhclo) {
      const io::MhcloFitting fitting = io::read_mhclo(*mhclo);
      const MatrixX3dR G = io::place_mhclo_garment(fitting, r.V_all);
      REQUIRE(G.allFinite());
      REQUIRE(G.col(1).minCoeff() > -0.05);
      REQUIRE(G.col(1).maxCoeff() < h);
    }
  }
}





TEST_CASE("params JSON files are read by key and bad ones name the problem", "[reshape][model]") {
  test::ScratchDir dir;
  test::write_text(dir / "p.json", R"({"height": 1.8, "shoulder_width": 0.4, "chest_girth": 1.0, "waist_girth": 0.84,
                                       "hip_girth": 0.98, "arm_length": 0.6, "leg_length": 0.82})");
  const ParameterVector p = read_parameters_json(dir / "p.json");
  REQUIRE(p[0] == 1.8);
  REQUIRE(p[6] == 0.82);
  test::write_text(dir / "nested.json", R"({"parameters": {"height": 1.8, "shoulder_width": 0.4, "chest_girth": 1.0,
                                           "waist_girth": 0.84, "hip_girth": 0.98, "arm_length": 0.6, "leg_length": 0.82}})");
  REQUIRE(read_parameters_json(dir / "nested.json") == p);
  test::write_text(dir / "missing.json", R"({"height": 1.8})");
  REQUIRE_THROWS_WITH(read_parameters_json(dir / "missing.json"), Catch::Contains("shoulder_width"));
  test::write_text(dir / "text.json", R"({"height": "tall", "shoulder_width": 0.4, "chest_girth": 1.0, "waist_girth": 0.84,
                                        "hip_girth": 0.98, "arm_length": 0.6, "leg_length": 0.82})");
  REQUIRE_THROWS_WITH(read_parameters_json(dir / "text.json"), Catch::Contains("not a number"));
}

TEST_CASE("mannequin shape model: topology, files, bad input, thread count", "[reshape][model]") {
  SECTION("reshaped mannequins are closed and free of self-intersections") {
    const ShapeModel& model = test::small_mannequin_model();
    REQUIRE(model.shape_template.name == "mannequin");
    const ReshapeResult r = reshape_body(model, model.feasibility.mean);
    REQUIRE(r.body.F == model.shape_template.F_body);
    test::require_valid_closed_body(r.body);
    REQUIRE(r.self_intersections.is_checked);
    REQUIRE(r.self_intersections.pairs_found == 0);  // nothing to repair: the body is untouched
    REQUIRE((r.measured - model.feasibility.mean).cwiseAbs().maxCoeff() < 1e-3);
  }
  SECTION("model files round-trip, damaged or foreign ones are refused") {
    const ShapeModel& model = test::small_mannequin_model();
    test::ScratchDir dir;
    {
      // 48 mannequins: both sexes have enough bodies for their own feasibility
      // Gaussian, and the file keeps them.
      const ShapeModel grouped = fit_shape_model(mannequin_training_set(48, 1));
      REQUIRE(grouped.feasibility.groups.size() == 2);
      REQUIRE(grouped.feasibility.groups[1].name == "male");
      write_shape_model(dir / "grouped.bin", grouped);
      const ShapeModel back = read_shape_model(dir / "grouped.bin");
      REQUIRE(back.feasibility.groups.size() == 2);
      REQUIRE(back.feasibility.groups[1].name == "male");
      REQUIRE(back.feasibility.groups[1].covariance_inverse == grouped.feasibility.groups[1].covariance_inverse);
      REQUIRE(back.feasibility.groups[0].threshold == grouped.feasibility.groups[0].threshold);
      const ParameterVector p = grouped.feasibility.groups[0].mean;
      REQUIRE(check_feasibility(back.feasibility, p).group == "female");
    }
    write_shape_model(dir / "m.bin", model);
    const ShapeModel back = read_shape_model(dir / "m.bin");
    const ParameterVector p = model.feasibility.mean;
    REQUIRE(predict_vertices(back, p) == predict_vertices(model, p));
    REQUIRE(back.feasibility.threshold == model.feasibility.threshold);
    REQUIRE(model.feasibility.max_conditional_z == 3.4);  // the mannequin population's limit
    REQUIRE(back.feasibility.max_conditional_z == model.feasibility.max_conditional_z);
    REQUIRE(back.shape_template.fingerprint() == model.shape_template.fingerprint());

    std::string bytes = read_file_to_string(dir / "m.bin");
    std::string damaged = bytes;
    damaged[damaged.size() / 2] ^= 0x10;
    test::write_text(dir / "damaged.bin", damaged);
    REQUIRE_THROWS_WITH(read_shape_model(dir / "damaged.bin"), Catch::Contains("checksum"));
    test::write_text(dir / "short.bin", bytes.substr(0, bytes.size() / 3));
    REQUIRE_THROWS_AS(read_shape_model(dir / "short.bin"), InvalidInput);
    std::string other_version = bytes;
    other_version[8] = 7;
    test::write_text(dir / "v7.bin", other_version);
    REQUIRE_THROWS_WITH(read_shape_model(dir / "v7.bin"), Catch::Contains("version 7"));
    // A version 1 file (before the feasibility groups: no group count) is still read.
    REQUIRE(model.feasibility.groups.empty());
    // Version 2 (no z limit): drop the limit and the checksum; read as no limit.
    std::string v2 = bytes.substr(0, bytes.size() - 16);
    v2[8] = 2;
    const std::uint64_t sum2 = fnv1a64(v2);
    v2.append(reinterpret_cast<const char*>(&sum2), sizeof sum2);
    test::write_text(dir / "v2.bin", v2);
    REQUIRE(read_shape_model(dir / "v2.bin").feasibility.max_conditional_z == 0);
    std::string v1 = bytes.substr(0, bytes.size() - 24);  // drop the z limit, the group count (0) and the checksum
    v1[8] = 1;
    const std::uint64_t sum = fnv1a64(v1);
    v1.append(reinterpret_cast<const char*>(&sum), sizeof sum);
    test::write_text(dir / "v1.bin", v1);
    const ShapeModel old = read_shape_model(dir / "v1.bin");
    REQUIRE(old.feasibility.groups.empty());
    REQUIRE(predict_vertices(old, p) == predict_vertices(model, p));
    REQUIRE(old.feasibility.threshold == model.feasibility.threshold);
    test::write_text(dir / "text.bin", "hello");
    REQUIRE_THROWS_WITH(read_shape_model(dir / "text.bin"), Catch::Contains("not a tryon shape model"));
    REQUIRE_THROWS_AS(read_shape_model(dir / "missing.bin"), IoError);

    if (const reshape::MakehumanData* data = test::makehuman_data()) {
      // The anthropometric MakeHuman population has one Gaussian per sex, the
      // slider sampling (a blend slider for sex) none.
      const auto& groups = test::small_makehuman_model().feasibility.groups;
      REQUIRE(groups.size() == 2);
      REQUIRE(groups[0].name == "female");
      REQUIRE(groups[1].name == "male");
      REQUIRE(makehuman_training_set(*data, 12, 1, MakehumanPopulation::sliders).groups.empty());
      REQUIRE_THROWS_WITH(check_model_template(model, makehuman_template(*data)), Catch::Contains("mannequin"));
      REQUIRE_NOTHROW(check_model_template(model, mannequin_template()));
    }
  }
  SECTION("bad values and unreasonable requests are refused unless forced") {
    const ShapeModel& model = test::small_mannequin_model();
    ParameterVector p = model.feasibility.mean;
    p[3] = -0.8;
    REQUIRE_THROWS_WITH(reshape_body(model, p), Catch::Contains("waist_girth"));
    p = model.feasibility.mean;
    p[0] = std::nan("");
    REQUIRE_THROWS_WITH(reshape_body(model, p), Catch::Contains("height is not a finite number"));
    p = model.feasibility.mean;
    p[3] = 1.5 * p[2];  // waist much larger than chest
    REQUIRE_THROWS_WITH(reshape_body(model, p), Catch::Contains("not reasonable") && Catch::Contains("waist_girth"));
    ReshapeOptions bad;
    bad.max_repair_iterations = 0;
    REQUIRE_THROWS_WITH(reshape_body(model, model.feasibility.mean, bad), Catch::Contains("max_repair_iterations"));
    ReshapeOptions forced;
    forced.is_forced = true;
    const ReshapeResult r = reshape_body(model, p, forced);
    REQUIRE_FALSE(r.feasibility.is_feasible);
    REQUIRE_FALSE(r.feasibility.reasons.empty());
  }
  SECTION("fitting does not depend on the thread count") {
    auto fit = [] {
      const TrainingSet t = mannequin_training_set(12, 5);
      return fit_shape_model(t);
    };
    ShapeModel one, many;
    {
      tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
      one = fit();
    }
    many = fit();
    REQUIRE(one.basis.cols() == many.basis.cols());
    REQUIRE(one.mean == many.mean);
    REQUIRE(one.prediction == many.prediction);
    REQUIRE(one.feasibility.threshold == many.feasibility.threshold);
  }
}

TEST_CASE("MakeHuman training shapes are separated where MakeHuman's targets make toes touch", "[reshape][data]") {
  TRYON_REQUIRE_MAKEHUMAN(data);
  // MakeHuman's own combination for the default human has touching toes ...
  const MatrixX3dR raw = reshape::makehuman_vertices(data, reshape::MakehumanShape{});
  TriangleMesh raw_body;
  raw_body.F = data.F_body;
  const reshape::ShapeTemplate t = reshape::makehuman_template(data);
  raw_body.V.resize(static_cast<Eigen::Index>(t.body_vertices.size()), 3);
  for (std::size_t i = 0; i < t.body_vertices.size(); ++i)
    raw_body.V.row(static_cast<Eigen::Index>(i)) = raw.row(t.body_vertices[i]);
  REQUIRE_FALSE(validate::self_intersecting_face_pairs(raw_body).empty());
  // ... and every training shape is free of them.
  const reshape::TrainingSet& held_out = test::makehuman_held_out();
  const validate::SelfIntersectionTopology topology(raw_body);
  for (int j = 0; j < held_out.shapes.cols(); ++j) {
    const Eigen::VectorXd x = held_out.shapes.col(j);
    const MatrixX3dR V = Eigen::Map<const MatrixX3dR>(x.data(), x.size() / 3, 3);
    TriangleMesh body = raw_body;
    for (std::size_t i = 0; i < t.body_vertices.size(); ++i)
      body.V.row(static_cast<Eigen::Index>(i)) = V.row(t.body_vertices[i]);
    REQUIRE(validate::self_intersecting_face_pairs(body, topology).empty());
  }
}
