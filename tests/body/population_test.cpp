// Population sampling: valid, deterministic, varied parameter sets.
#include "support/test_support.h"

#include "tryon/body/population.h"
#include "tryon/core/errors.h"

using namespace tryon;

TEST_CASE("sample_population: deterministic, every member valid, members differ", "[body]") {
  const auto a = body::sample_population(200, 5), b = body::sample_population(200, 5), c = body::sample_population(200, 6);
  REQUIRE(a.size() == 200);
  double min_h = 10, max_h = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    REQUIRE_NOTHROW(body::check_body_parameters(a[i].parameters));
    REQUIRE(a[i].parameters.height == b[i].parameters.height);
    REQUIRE(a[i].parameters.waist_girth == b[i].parameters.waist_girth);
    REQUIRE(a[i].seed == b[i].seed);
    REQUIRE(a[i].seed != 0);
    min_h = std::min(min_h, a[i].parameters.height);
    max_h = std::max(max_h, a[i].parameters.height);
  }
  REQUIRE(a[0].parameters.height != c[0].parameters.height);
  REQUIRE(a[0].parameters.height != a[1].parameters.height);
  REQUIRE(max_h - min_h > 0.2);  // a spread of statures, not one body
  REQUIRE_THROWS_WITH(body::sample_population(0, 1), Catch::Contains("[1, 10000]"));
  REQUIRE_THROWS_AS(body::sample_population(20000, 1), InvalidInput);
}
