// Contact response (issue 18): body self-contact pushed to a shared surface
// and proven free of self-intersection; garments pushed out of the body and
// proven clean by the verifier, never called clean without the proof.
#include "tryon/contact/body_contact.h"
#include "tryon/contact/garment_response.h"
#include "tryon/core/atomic_file.h"
#include "tryon/core/errors.h"
#include "tryon/core/geometry.h"
#include "tryon/core/mesh.h"
#include "tryon/pipeline/animate.h"
#include "tryon/validate/intersections.h"
#include "tryon/verify/frame_verifier.h"

#include "support/test_support.h"

#include <catch2/catch.hpp>

#include <cmath>

using namespace tryon;

namespace {

// Two spheres of radius r as one closed body, centres at x = -c and x = +c.
TriangleMesh two_spheres(double r, double c) {
  const TriangleMesh s = make_icosphere(3, r);
  TriangleMesh m;
  m.V.resize(2 * s.num_vertices(), 3);
  m.F.resize(2 * s.num_faces(), 3);
  for (int i = 0; i < 2; ++i) {
    const double x = i == 0 ? -c : c;
    for (int v = 0; v < s.num_vertices(); ++v) m.V.row(i * s.num_vertices() + v) = s.V.row(v) + Eigen::RowVector3d(x, 0, 0);
    m.F.block(i * s.num_faces(), 0, s.num_faces(), 3) = s.F.array() + i * s.num_vertices();
  }
  return m;
}

double min_distance_between_halves(const MatrixX3dR& V) {
  const int h = static_cast<int>(V.rows() / 2);
  double d = std::numeric_limits<double>::infinity();
  for (int a = 0; a < h; ++a)
    for (int b = h; b < 2 * h; ++b) d = std::min(d, (V.row(a) - V.row(b)).norm());
  return d;
}

// V (two_spheres' topology, rest's faces) is free of self-intersection by
// the exact test, and both spheres moved from V_posed.
void check_free_and_both_sides_moved(const TriangleMesh& rest, const MatrixX3dR& V, const MatrixX3dR& V_posed) {
  TriangleMesh after = rest;
  after.V = V;
  CHECK(validate::self_intersecting_face_pairs(after).empty());
  const int h = rest.num_vertices() / 2;
  double moved_left = 0, moved_right = 0;
  for (int v = 0; v < 2 * h; ++v) (v < h ? moved_left : moved_right) += (V.row(v) - V_posed.row(v)).norm();
  CHECK(moved_left > 0);
  CHECK(moved_right > 0);
}

}  // namespace

TEST_CASE("Body contact: two overlapping parts meet at a shared surface, proven free of self-intersection",
          "[contact]") {
  const double r = 0.05, gap = 0.004;
  const TriangleMesh rest = two_spheres(r, 0.06);  // 2 cm apart at rest
  contact::BodyContactOptions o;
  o.gap = gap;
  contact::BodyContactResolver resolver(rest, o);
  CHECK(resolver.rest_pairs().empty());
  // Posed: the parts driven 1 cm into each other (as skinning does to an arm and the torso).
  MatrixX3dR V = two_spheres(r, 0.045).V;
  const MatrixX3dR V_posed = V;
  const contact::BodyContactResult res = resolver.resolve(V);
  INFO(res.reason);
  CHECK(res.pairs_before > 0);
  REQUIRE(res.is_proven_free);
  CHECK(res.pairs_after == 0);
  // The proof, again, by the exact test on its own; both sides were pushed
  // (a shared surface, not one part shoved away) and the gap is left
  // between them.
  check_free_and_both_sides_moved(rest, V, V_posed);
  const int h = rest.num_vertices() / 2;
  CHECK(min_distance_between_halves(V) >= 0.5 * gap);
  // Local: the far halves of the spheres did not move; no push exceeds the
  // overlap and the gap together.
  for (int v = 0; v < 2 * h; ++v)
    if (std::abs(V_posed(v, 0)) > 0.05) CHECK(V.row(v) == V_posed.row(v));
  CHECK(res.max_displacement <= 0.01 + gap);
  CHECK(res.contact_vertices > 0);
  CHECK(res.moved_vertices >= res.contact_vertices);
  // Volume roughly kept: the two flattened caps only.
  CHECK(res.volume_change < 0);
  CHECK(res.volume_change > -0.05);
}

TEST_CASE("Body contact: a body without self-intersection is left as it is", "[contact]") {
  const TriangleMesh rest = two_spheres(0.05, 0.06);
  contact::BodyContactResolver resolver(rest);
  MatrixX3dR V = rest.V;
  const contact::BodyContactResult res = resolver.resolve(V);
  CHECK(res.is_proven_free);
  CHECK(res.pairs_before == 0);
  CHECK(res.rounds == 0);
  CHECK(res.moved_vertices == 0);
  CHECK(V == rest.V);
}

TEST_CASE("Body contact: parts close without intersecting are pushed apart to the gap near the points given, "
          "and only there", "[contact]") {
  const double r = 0.05, gap = 0.01;
  const TriangleMesh rest = two_spheres(r, 0.07);
  contact::BodyContactOptions o;
  o.gap = gap;
  contact::BodyContactResolver resolver(rest, o);
  // Posed 3 mm apart (an arm a few millimetres from the torso: no
  // self-intersection, and no room for the cloth between them).
  MatrixX3dR V = two_spheres(r, 0.0515).V;
  const MatrixX3dR V_posed = V;
  REQUIRE(min_distance_between_halves(V) < 0.004);
  // Nothing is widened far from the points: a point at the far side of the left part.
  {
    MatrixX3dR W = V;
    const contact::BodyContactResult far = resolver.widen_gaps(W, {Eigen::Vector3d(-0.0515 - r, 0, 0)});
    CHECK(far.moved_vertices == 0);
    CHECK(W == V);
  }
  // Near the narrow gap (its middle, where a garment would be caught).
  const contact::BodyContactResult res = resolver.widen_gaps(V, {Eigen::Vector3d(0, 0, 0)});
  INFO(res.reason);
  CHECK(res.pairs_before == 0);
  CHECK(res.pairs_after == 0);
  REQUIRE(res.is_proven_free);
  CHECK(res.contact_vertices > 0);
  // Both sides moved back, and the gap where they faced each other is wider.
  check_free_and_both_sides_moved(rest, V, V_posed);
  const int h = rest.num_vertices() / 2;
  // Both sides pushed back by (gap - s) / 2: the gap, up to the falloff and the vertices between the seeds.
  CHECK(min_distance_between_halves(V) > 0.8 * gap);
  CHECK(res.max_displacement <= 0.5 * gap);
  // The far sides did not move.
  for (int v = 0; v < 2 * h; ++v)
    if (std::abs(V_posed(v, 0)) > 0.06) CHECK(V.row(v) == V_posed.row(v));
}

TEST_CASE("Body contact: skin creased into itself (a fold, no other part) is relaxed and proven free", "[contact]") {
  const TriangleMesh rest = make_icosphere(3, 0.05);
  contact::BodyContactResolver resolver(rest);
  REQUIRE(resolver.rest_pairs().empty());
  // Vertex 0 dragged along the surface past a neighbour (as skinning folds
  // a belly in a deep crouch): its faces fold over the next ring.
  int u = -1;
  for (int f = 0; f < rest.num_faces() && u < 0; ++f)
    for (int k = 0; k < 3; ++k)
      if (rest.F(f, k) == 0) u = rest.F(f, (k + 1) % 3);
  REQUIRE(u >= 0);
  MatrixX3dR V = rest.V;
  const Eigen::RowVector3d p = rest.V.row(0) + 2.2 * (rest.V.row(u) - rest.V.row(0));
  V.row(0) = 0.05 * p.normalized();
  TriangleMesh folded = rest;
  folded.V = V;
  REQUIRE_FALSE(validate::self_intersecting_face_pairs(folded).empty());
  const MatrixX3dR V_posed = V;
  const contact::BodyContactResult res = resolver.resolve(V);
  INFO(res.reason);
  CHECK(res.pairs_before > 0);
  REQUIRE(res.is_proven_free);
  CHECK(res.reason.empty());
  folded.V = V;
  CHECK(validate::self_intersecting_face_pairs(folded).empty());
  // Local: nothing farther than 2 cm from the fold moved.
  for (int v = 0; v < rest.num_vertices(); ++v)
    if ((V_posed.row(v) - p).norm() > 0.02 && (V_posed.row(v) - rest.V.row(0)).norm() > 0.02)
      CHECK(V.row(v) == V_posed.row(v));
}

TEST_CASE("Body contact: bad options and a posed body of another size are refused", "[contact]") {
  const TriangleMesh rest = two_spheres(0.05, 0.06);
  contact::BodyContactOptions o;
  o.gap = std::nan("");
  CHECK_THROWS_AS(contact::BodyContactResolver(rest, o), InvalidInput);
  o = {};
  o.falloff_lambda = 0;
  CHECK_THROWS_AS(contact::BodyContactResolver(rest, o), InvalidInput);
  contact::BodyContactResolver resolver(rest);
  MatrixX3dR V = rest.V.topRows(10);
  CHECK_THROWS_AS(resolver.resolve(V), InvalidInput);
}

TEST_CASE("Garment response: a dent pushed into the body is pushed out and proven clean, and its correction carries over",
          "[contact]") {
  const TriangleMesh body = make_icosphere(3, 0.1);
  TriangleMesh garment = make_icosphere(3, 0.11);  // 1 cm of ease all round
  verify::SequenceVerifier verifier(body, garment);
  MatrixX3dR dented = garment.V;
  for (int v = 0; v < dented.rows(); ++v)
    if (dented(v, 0) > 0.08) dented.row(v) *= 0.85;  // a patch 0.65 cm inside the body
  const verify::FrameReport raw = verifier.verify(body.V, dented);
  REQUIRE(raw.status == verify::FrameStatus::Penetrating);

  contact::GarmentContactResponder responder(garment);
  MatrixX3dR V;
  const contact::GarmentResponseResult r1 = responder.respond(body, dented, raw, verifier, verifier, V);
  INFO(r1.reason);
  REQUIRE(r1.report.status == verify::FrameStatus::Clean);
  CHECK_FALSE(r1.is_uncorrected);
  CHECK(r1.rounds >= 1);
  CHECK(r1.pushed_vertices > 0);
  // The proof, again, from nothing but the meshes.
  garment.V = V;
  CHECK(verify::verify_frame(body, garment).status == verify::FrameStatus::Clean);
  // Local: the far side did not move; the correction is about the dent's depth.
  for (int v = 0; v < V.rows(); ++v)
    if (dented(v, 0) < 0) CHECK(V.row(v) == dented.row(v));
  CHECK(r1.max_correction > 0.005);
  CHECK(r1.max_correction < 0.03);
  CHECK(r1.ease_change_max > 0);  // the dent's ease grew back
  // The garment against itself, from the meshes alone: the pairs crossing
  // after the response that did not before it.
  {
    TriangleMesh raw_garment = garment;
    raw_garment.V = dented;
    const auto pairs_raw = validate::self_intersecting_face_pairs(raw_garment);
    const auto pairs_now = validate::self_intersecting_face_pairs(garment);
    std::vector<std::array<int, 2>> made;
    std::set_difference(pairs_now.begin(), pairs_now.end(), pairs_raw.begin(), pairs_raw.end(),
                        std::back_inserter(made));
    CHECK(r1.self_intersections_made == static_cast<int>(made.size()));
  }

  // The same frame again: the carried correction keeps it clean without a jump.
  const contact::GarmentResponseResult r2 = responder.respond(body, dented, raw, verifier, verifier, V);
  REQUIRE(r2.report.status == verify::FrameStatus::Clean);
  CHECK(r2.max_correction_change < r1.max_correction);
  // A clean frame after it: the correction decays (carried, not dropped at once).
  const verify::FrameReport clean_raw = verifier.verify(body.V, make_icosphere(3, 0.11).V);
  REQUIRE(clean_raw.status == verify::FrameStatus::Clean);
  const contact::GarmentResponseResult r3 =
      responder.respond(body, make_icosphere(3, 0.11).V, clean_raw, verifier, verifier, V);
  CHECK(r3.report.status == verify::FrameStatus::Clean);
  CHECK(r3.max_correction > 0);
  CHECK(r3.max_correction < r2.max_correction);
  // After a reset, a clean frame costs nothing and is returned as it is.
  responder.reset();
  const contact::GarmentResponseResult r4 =
      responder.respond(body, make_icosphere(3, 0.11).V, clean_raw, verifier, verifier, V);
  CHECK(r4.is_uncorrected);
  CHECK(r4.rounds == 0);
  CHECK(r4.moved_vertices == 0);
}

TEST_CASE("Garment response: a frame that needs more than the correction limit is left unresolved, not shredded",
          "[contact]") {
  const TriangleMesh body = make_icosphere(3, 0.1);
  const TriangleMesh garment = make_icosphere(3, 0.11);
  verify::SequenceVerifier verifier(body, garment);
  MatrixX3dR deep = garment.V;
  for (int v = 0; v < deep.rows(); ++v)
    if (deep(v, 0) > 0.06) deep.row(v) *= 0.45;  // 6 cm deep into the body
  const verify::FrameReport raw = verifier.verify(body.V, deep);
  REQUIRE(raw.status == verify::FrameStatus::Penetrating);
  contact::GarmentResponseOptions o;
  o.correction_limit = 0.02;
  contact::GarmentContactResponder responder(garment, o);
  MatrixX3dR V;
  const contact::GarmentResponseResult r = responder.respond(body, deep, raw, verifier, verifier, V);
  CHECK(r.report.status == verify::FrameStatus::Penetrating);
  CHECK_FALSE(r.reason.empty());
  CHECK(r.max_correction <= 0.02 + 1e-12);
  for (int v = 0; v < V.rows(); ++v) CHECK((V.row(v) - deep.row(v)).norm() <= 0.02 + 1e-12);
  o.correction_limit = 0;
  CHECK_THROWS_AS(contact::GarmentContactResponder(garment, o), InvalidInput);
}

TEST_CASE("Garment response: an undecided frame is never made clean", "[contact]") {
  const TriangleMesh body = make_icosphere(3, 0.1);
  const TriangleMesh garment = make_icosphere(3, 0.11);
  verify::SequenceVerifier verifier(body, garment);
  MatrixX3dR bad = garment.V;
  bad(0, 0) = std::nan("");
  const verify::FrameReport raw = verifier.verify(body.V, bad);
  REQUIRE(raw.status == verify::FrameStatus::Undecided);
  contact::GarmentContactResponder responder(garment);
  MatrixX3dR V;
  const contact::GarmentResponseResult r = responder.respond(body, bad, raw, verifier, verifier, V);
  CHECK(r.report.status == verify::FrameStatus::Undecided);
  CHECK_FALSE(r.reason.empty());
}

TEST_CASE("Pipeline: hard poses (arms against the torso, deep elbow and knee flexion) end clean or unresolved with "
          "a reason, never better than proven",
          "[contact][pipeline]") {
  for (const double arm_drop : {85.0, 60.0}) {
    pipeline::PipelineConfig c = pipeline::demo_config("", true);
    c.motion.bvh.clear();
    c.motion.walk.arm_drop_deg = arm_drop;  // abduction 5 and 30 degrees
    c.motion.walk.elbow_bend_deg = 90;
    c.motion.walk.knee_amplitude_deg = 90;
    c.motion.walk.duration_s = 1.2;
    c.output.pictures = c.output.glb = c.output.video = false;
    test::ScratchDir dir;
    const pipeline::AnimationResult res = pipeline::run_animation(c, dir / "out");
    INFO("arm drop " << arm_drop);
    const auto& v = res.report.at("verdict");
    REQUIRE(v.contains("raw"));
    int raw_clean = 0, clean = 0;
    for (const pipeline::FrameVerdict& f : res.frames) {
      raw_clean += f.is_raw_clean ? 1 : 0;
      clean += f.is_clean ? 1 : 0;
      // Every frame is proven clean or listed unresolved with its reason.
      CHECK(f.is_clean != f.is_unresolved);
      if (f.is_unresolved) {
        bool has_reason = false;
        for (const pipeline::GarmentResponseSummary& g : f.responses) has_reason = has_reason || !g.reason.empty();
        CHECK(has_reason);
      }
      // The body contact never leaves more self-intersections than skinning made.
      CHECK(f.body_contact.pairs_after <= f.body_contact.pairs_before);
      if (f.body_contact.pairs_after < f.body_contact.pairs_before) CHECK(f.body_contact.contact_vertices > 0);
    }
    CHECK(v.at("raw").at("frames_clean") == raw_clean);
    CHECK(v.at("frames_clean") == clean);
    CHECK(v.at("frames_unresolved") == static_cast<int>(res.frames.size()) - clean);
    CHECK(clean >= raw_clean);
    // The garment against itself: the totals are the frames' own counts,
    // and a frame the response did not move made none.
    int crossing_frames = 0, most = 0;
    for (const pipeline::FrameVerdict& f : res.frames) {
      int made = 0;
      for (const pipeline::GarmentResponseSummary& g : f.responses) {
        made += g.self_intersections_made;
        if (g.moved_vertices == 0) CHECK(g.self_intersections_made == 0);
      }
      crossing_frames += made > 0 ? 1 : 0;
      most = std::max(most, made);
    }
    CHECK(v.at("contact").at("frames_with_garment_self_intersections_made") == crossing_frames);
    CHECK(v.at("contact").at("max_garment_self_intersections_made") == most);
  }
}

TEST_CASE("Garment response: the crossings its pushes make at the armpits are moved apart on every frame, judged clean",
          "[contact][pipeline]") {
  // Arms 5 degrees from the torso: the pushes move the sleeve and the side
  // panel through each other. With the untangling, fewer crossings are left,
  // each frame that keeps it is proven clean, and the counts add up.
  auto run = [](int passes) {
    pipeline::PipelineConfig c = pipeline::demo_config("", true);
    c.motion.bvh.clear();
    c.motion.walk.arm_drop_deg = 85;
    c.motion.walk.elbow_bend_deg = 90;
    c.motion.walk.knee_amplitude_deg = 90;
    c.motion.walk.duration_s = 1.2;
    c.output.pictures = c.output.glb = c.output.video = false;
    c.verify.response_untangle_passes = passes;
    test::ScratchDir dir;
    return pipeline::run_animation(c, dir / "out");
  };
  const pipeline::AnimationResult off = run(0), on = run(24);
  REQUIRE(off.frames.size() == on.frames.size());
  int made_off = 0, made_on = 0, kept = 0;
  for (std::size_t k = 0; k < on.frames.size(); ++k) {
    for (const pipeline::GarmentResponseSummary& g : off.frames[k].responses) {
      made_off += g.self_intersections_made;
      CHECK(g.untangling.empty());  // off: never run
      CHECK(g.untangled_vertices == 0);
    }
    for (const pipeline::GarmentResponseSummary& g : on.frames[k].responses) {
      made_on += g.self_intersections_made;
      CHECK(g.self_intersections_made <= g.self_intersections_made_by_pushes);
      if (g.untangling == "kept") {
        ++kept;
        CHECK(on.frames[k].is_clean);
        CHECK(g.untangled_vertices > 0);
        CHECK(g.self_intersections_made < g.self_intersections_made_by_pushes);
      } else {
        CHECK(g.self_intersections_made == g.self_intersections_made_by_pushes);
      }
    }
  }
  INFO(made_off << " crossings made without the untangling, " << made_on << " with it, " << kept << " frames kept it");
  REQUIRE(made_off > 0);  // the case makes crossings
  CHECK(kept > 0);
  CHECK(made_on < made_off);
  CHECK(on.report.at("verdict").at("contact").at("frames_with_garment_untangled") == kept);
  // The untangling never costs a frame its proof.
  CHECK(on.report.at("verdict").at("frames_clean") >= off.report.at("verdict").at("frames_clean"));
  WARN(made_off << " crossings made without the untangling, " << made_on << " with it, " << kept << " frames kept it");
}

TEST_CASE("Pipeline: sitting (thighs against the belly), crossed legs and kneeling (calves against the thighs) end "
          "clean or unresolved with a reason",
          "[contact][pipeline]") {
  // data/examples/make_pose_bvh.py wrote these (13 frames from the T-pose).
  for (const char* motion : {"sit.bvh", "crossed_legs.bvh", "kneel.bvh"}) {
    pipeline::PipelineConfig c = pipeline::demo_config("", true);
    c.motion.bvh = std::string(TRYON_SOURCE_DIR) + "/data/examples/" + motion;
    c.motion.fps = 25;  // all 13 frames
    c.garments[0].generate = "suit";  // the legs and the belly covered
    c.garments[0].faces = 6000;
    c.output.pictures = c.output.glb = c.output.video = false;
    test::ScratchDir dir;
    const pipeline::AnimationResult res = pipeline::run_animation(c, dir / "out");
    INFO(motion);
    int raw_clean = 0, clean = 0, body_contact = 0, parts_named = 0;
    for (const pipeline::FrameVerdict& f : res.frames) {
      raw_clean += f.is_raw_clean ? 1 : 0;
      clean += f.is_clean ? 1 : 0;
      body_contact += f.body_contact.pairs_before > 0 ? 1 : 0;
      CHECK(f.is_clean != f.is_unresolved);
      CHECK(f.body_contact.pairs_after <= f.body_contact.pairs_before);
      // A pair the body contact left is named by the parts it joins.
      CHECK((f.body_contact.pairs_after > 0) == (f.body_contact.first_pair_left[0] >= 0));
      if (f.body_contact.pairs_after > 0) {
        ++parts_named;
        CHECK_THAT(f.body_contact.parts_left, Catch::Matches("[a-z ]+ against [a-z ]+"));
      }
      if (f.is_unresolved)
        for (const pipeline::GarmentResponseSummary& g : f.responses) CHECK_FALSE(g.reason.empty());
    }
    // A hard pose: the skinned body meets itself and the raw frames penetrate.
    CHECK(body_contact > 0);
    INFO(parts_named << " frames with body pairs left, each named");
    CHECK(raw_clean < static_cast<int>(res.frames.size()));
    CHECK(clean >= raw_clean);
  }
}

TEST_CASE("Pipeline: contact settings are checked and --raw switches both off", "[contact][pipeline]") {
  pipeline::PipelineConfig c = pipeline::demo_config("", true);
  c.rig.contact = "on";
  CHECK_THROWS_WITH(pipeline::check_pipeline_config(c), Catch::Contains("/rig/contact"));
  c = pipeline::demo_config("", true);
  c.verify.clearance_threshold = 0.002;  // above the response clearance: a push could never satisfy it
  CHECK_THROWS_WITH(pipeline::check_pipeline_config(c), Catch::Contains("/verify/response_clearance"));
  c = pipeline::demo_config("", true);
  c.rig.contact_gap = 0.2;
  CHECK_THROWS_WITH(pipeline::check_pipeline_config(c), Catch::Contains("/rig/contact_gap"));
  // The keys round-trip through the written configuration.
  c = pipeline::demo_config("", true);
  c.rig.contact = "off";
  c.verify.contact_response = "off";
  c.rig.contact_gap = 0.003;
  const pipeline::PipelineConfig back = pipeline::parse_pipeline_config(pipeline::config_to_json(c), "test");
  CHECK(back.rig.contact == "off");
  CHECK(back.verify.contact_response == "off");
  CHECK(back.rig.contact_gap == 0.003);

  test::ScratchDir dir;
  const test::CommandResult r = test::run_tryon({"animate", "--walk", "--generate-garment", "shirt", "--raw",
                                                 "--last-frame", "3", "--no-video", "--no-glb", "--no-fail", "--out",
                                                 (dir / "raw").string()});
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const nlohmann::json report = test::read_json(dir / "raw" / "report.json");
  CHECK(report.at("verdict").at("contact").at("body_contact") == "off");
  CHECK(report.at("verdict").at("contact").at("garment_response") == "off");
  CHECK_FALSE(report.at("verdict").contains("raw"));
  CHECK(report.at("config").at("rig").at("contact") == "off");
}

TEST_CASE("Pipeline: output.frames writes each chosen frame as verified, and tryon verify --frames agrees",
          "[contact][pipeline]") {
  pipeline::PipelineConfig c = pipeline::demo_config("", true);
  c.motion.bvh.clear();
  c.motion.walk.arm_drop_deg = 85;  // arms against the torso: the response has work to do
  c.motion.walk.duration_s = 0.5;
  c.output.pictures = c.output.glb = c.output.video = false;
  c.output.frames = "ply";
  c.output.frame_list = {0, 2, 4};
  test::ScratchDir dir;
  const std::filesystem::path out = dir / "out";
  const pipeline::AnimationResult res = pipeline::run_animation(c, out);
  REQUIRE(res.frames.size() > 4);
  for (const char* f : {"rest_body.ply", "rest_garment.ply", "body_0.ply", "garment_0.ply", "body_2.ply",
                        "garment_2.ply", "body_4.ply", "garment_4.ply"})
    CHECK(std::filesystem::exists(out / "frames" / f));
  CHECK_FALSE(std::filesystem::exists(out / "frames" / "body_1.ply"));
  // The files are listed as outputs of the run.
  const nlohmann::json outputs = res.report.at("outputs");
  CHECK(std::find(outputs.begin(), outputs.end(), "frames/garment_2.ply") != outputs.end());
  // Another tool (here our own command line) reaches the same verdicts from the files alone.
  const test::CommandResult v =
      test::run_tryon({"verify", "--body", (out / "frames" / "rest_body.ply").string(), "--garment",
                       (out / "frames" / "rest_garment.ply").string(), "--frames", (out / "frames").string(),
                       "--report", (dir / "verify.json").string(), "-q"});
  INFO(v.output);
  const nlohmann::json vr = test::read_json(dir / "verify.json");
  int checked = 0;
  for (const nlohmann::json& f : vr.at("frames")) {
    if (f.at("frame") == "rest") continue;
    const int k = std::stoi(f.at("frame").get<std::string>());
    CHECK(f.at("status") == res.frames[k].garments[0].status);
    CHECK(f.at("counts").at("inside_vertices") == res.frames[k].garments[0].inside_vertices);
    ++checked;
  }
  CHECK(checked == 3);

  // A listed frame the run does not verify is refused before any frame is made.
  c.verify.every_frame = false;
  c.output.frame_list = {1};
  CHECK_THROWS_WITH(pipeline::run_animation(c, dir / "other"), Catch::Contains("/output/frame_list"));
  CHECK_FALSE(std::filesystem::exists(dir / "other" / "frames" / "rest_body.ply"));
  c.output.frames = "stl";
  CHECK_THROWS_WITH(pipeline::check_pipeline_config(c), Catch::Contains("/output/frames"));
}

TEST_CASE("Animate: a garment not clean at rest is named before the frame loop, and the run is never clean",
          "[contact][pipeline][makehuman]") {
  const auto base = test::find_data("makehuman/base.obj");
  const auto mhclo = test::find_data("makehuman/clothes/male_casualsuit01/male_casualsuit01.mhclo");
  const auto obj = test::find_data("makehuman/clothes/male_casualsuit01/male_casualsuit01.obj");
  if (!base || !mhclo || !obj) {
    test::skip_test("the MakeHuman data is not installed");
    return;
  }
  test::ScratchDir dir;
  const std::string placed = (dir / "suit.obj").string();
  REQUIRE(test::run_tryon({"mhclo-place", "--base", base->string(), "--mhclo", mhclo->string(), "--garment",
                           obj->string(), "-o", placed, "--scale", "0.1", "-q"})
              .exit_code == 0);
  // Placed by its .mhclo and not refitted, the suit penetrates the body at rest.
  const test::CommandResult r =
      test::run_tryon({"animate", "--body", base->string(), "--group", "body", "--scale", "0.1", "--garment", placed,
                       "--no-refit", "--walk", "--last-frame", "1", "--no-video", "--no-glb", "--out",
                       (dir / "out").string()});
  INFO(r.output);
  CHECK(r.exit_code == 3);
  CHECK_THAT(r.output, Catch::Contains("is penetrating at rest (no refit)") && Catch::Contains("e.g. vertex"));
  // Named before the frames: the warning comes before the frame stage's progress.
  const std::size_t warning = r.output.find("at rest (no refit)"), frames = r.output.find("frames: done");
  REQUIRE(frames != std::string::npos);
  CHECK(warning < frames);
  const nlohmann::json report = test::read_json(dir / "out" / "report.json");
  CHECK(report.at("verdict").at("all_clean") == false);
  CHECK_THAT(report.at("verdict").at("rest_pose")[0].at("problem").get<std::string>(), Catch::Contains("inside"));
  CHECK(report.at("rest_body").at("self_intersecting_pairs") == 0);
}

TEST_CASE("Animate: on the MakeHuman body the self-intersections the contact leaves are named by the body parts",
          "[contact][pipeline][makehuman]") {
  // CMU 131_02 stands with the hands pressed against the hips: skinning
  // drives hands into thighs, which the body contact does not always undo.
  TRYON_REQUIRE_DATA(base, "makehuman/base.obj");
  TRYON_REQUIRE_DATA(motion, "bvh/cmu_131_02.bvh");
  test::ScratchDir dir;
  test::place_makehuman_garment("male_casualsuit01", dir / "suit.obj", 0.1);
  const test::CommandResult r = test::run_tryon(
      {"animate", "--body", base.string(), "--group", "body", "--scale", "0.1", "--garment", (dir / "suit.obj").string(),
       "--motion", motion.string(), "--last-frame", "60", "--fps", "10", "--no-video", "--no-glb", "--out",
       (dir / "out").string(), "--no-fail", "-q"});
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const nlohmann::json report = test::read_json(dir / "out" / "report.json");
  int named = 0;
  for (const nlohmann::json& f : report.at("frames")) {
    if (!f.contains("body_contact")) continue;
    const nlohmann::json& bc = f.at("body_contact");
    INFO("frame " << f.at("frame"));
    CHECK((bc.at("pairs_after") > 0) == bc.contains("parts_left"));
    if (!bc.contains("parts_left")) continue;
    ++named;
    const std::string parts = bc.at("parts_left");
    CHECK_THAT(parts, Catch::Matches("(left |right )?[a-z ]+ against (left |right )?[a-z ]+"));
    CHECK(bc.at("first_pair_left").size() == 2);
  }
  // The hands pressed into the hips: some frame keeps a pair, and it involves a hand.
  REQUIRE(named > 0);
  bool hand = false;
  for (const nlohmann::json& f : report.at("frames"))
    if (f.contains("body_contact") && f.at("body_contact").contains("parts_left"))
      hand = hand || f.at("body_contact").at("parts_left").get<std::string>().find("hand") != std::string::npos;
  CHECK(hand);
  // The page's per-frame table says it.
  CHECK_THAT(read_file_to_string(dir / "out" / "report.html"), Catch::Contains("body: right hand against"));
}
