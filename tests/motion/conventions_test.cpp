#include "motion/motion_test_support.h"

#include "tryon/core/errors.h"
#include "tryon/motion/conventions.h"

using namespace tryon;
using namespace tryon::motion;

namespace {

SourceConventions detect(const BvhMotion& m, const ConventionOptions& o = {}) {
  return detect_conventions(m, automatic_joint_mapping(m), human_skeleton(), o);
}

// Rx(+90): y -> z, z -> -y (a y-up file becomes z-up, facing -y).
Eigen::Matrix3d y_up_to_z_up() {
  Eigen::Matrix3d R;
  R << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  return R;
}

}  // namespace

TEST_CASE("Conventions: the data files are y-up, facing +z, in CMU units or centimetres", "[motion][conventions][data]") {
  for (const auto& fx : test::bvh_fixtures()) {
    INFO(fx.label);
    const SourceConventions c = detect(read_bvh(fx.path));
    REQUIRE(c.up_detected);
    REQUIRE(axis_name(c.up) == "+y");
    REQUIRE(axis_name(c.left) == "+x");
    REQUIRE(axis_name(c.facing) == "+z");
    REQUIRE(c.to_ours.angularDistance(Eigen::Quaterniond::Identity()) < 1e-15);
    REQUIRE(c.unit_detected);
    if (fx.label == "Boxing_Toes") {
      REQUIRE(c.unit_name == "centimetre");
    } else {
      REQUIRE(c.unit_name == "CMU (1/0.45 inch)");
    }
    REQUIRE(c.height_units * c.unit_m > 1.3);
    REQUIRE(c.height_units * c.unit_m < 1.9);
  }
}

TEST_CASE("Conventions: a z-up file is detected, and given axes and units win", "[motion][conventions]") {
  const BvhMotion y_up = parse_bvh(test::stick_figure_bvh(), "stick.bvh");
  const SourceConventions cy = detect(y_up);
  REQUIRE(axis_name(cy.up) == "+y");
  REQUIRE(cy.unit_name == "centimetre");
  REQUIRE(cy.height_units == Approx(92 + 12 + 14 + 20 + 10 + 18 - 0).margin(1e-9));

  const BvhMotion z_up = test::rotate_axes(y_up, y_up_to_z_up());
  const SourceConventions cz = detect(z_up);
  REQUIRE(cz.up_detected);
  REQUIRE(axis_name(cz.up) == "+z");
  REQUIRE(axis_name(cz.left) == "+x");
  REQUIRE(axis_name(cz.facing) == "-y");
  // to_ours takes the file's axes to ours.
  REQUIRE((cz.to_ours * Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitY()).norm() < 1e-15);
  REQUIRE((cz.to_ours * -Eigen::Vector3d::UnitY() - Eigen::Vector3d::UnitZ()).norm() < 1e-15);
  REQUIRE(cz.height_units == Approx(cy.height_units));

  ConventionOptions given;
  given.up = UpAxis::PlusY;
  given.unit_m = 0.025;
  const SourceConventions forced = detect(z_up, given);
  REQUIRE_FALSE(forced.up_detected);
  REQUIRE(axis_name(forced.up) == "+y");
  REQUIRE(forced.unit_m == 0.025);
  REQUIRE(forced.unit_name == "given");
  REQUIRE_FALSE(forced.unit_detected);

  // A figure 1000 times too large for any known unit: units unknown.
  BvhMotion huge = y_up;
  for (auto& j : huge.joints) {
    j.offset *= 1e6;
    j.end_site *= 1e6;
  }
  const SourceConventions ch = detect(huge);
  REQUIRE(ch.unit_name == "unknown");
  REQUIRE(ch.unit_m == 0);

  REQUIRE(parse_up_axis("Z") == UpAxis::PlusZ);
  REQUIRE(parse_up_axis("+y") == UpAxis::PlusY);
  REQUIRE(parse_up_axis("-z") == UpAxis::MinusZ);
  REQUIRE_THROWS_AS(parse_up_axis("up"), InvalidInput);
}
