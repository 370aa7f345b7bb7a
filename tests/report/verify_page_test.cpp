// The page of `tryon verify --report` (issue 22): the report kind is
// recognised, the banner's status follows the summary, and every frame's
// counts are on the page tied to their JSON pointers.
#include "report/report_checks.h"

#include "tryon/report/report_html.h"
#include "tryon/report/verify_page.h"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

using nlohmann::json;

namespace {

json verify_frame(const std::string& name, const std::string& status, int inside, int pairs, double depth) {
  json inside_list = json::array();
  if (inside > 0) inside_list.push_back({{"vertex", 4}, {"position", {0, 1, 0}}, {"depth", depth}, {"winding_number", 1}});
  return {{"frame", name},
          {"status", status},
          {"reason", ""},
          {"counts", {{"inside_vertices", inside}, {"intersecting_pairs", pairs}, {"touching_vertices", 0},
                      {"too_close_vertices", 0}, {"tolerated_contacts", 0}}},
          {"inside_vertices", inside_list},
          {"clearance", {{"min", 0.003}, {"p01", 0.004}, {"mean", 0.01}, {"argmin_vertex", 2}}}};
}

json verify_report() {
  return {{"format", "tryon-verify-report"},
          {"version", 1},
          {"body", "body.obj"},
          {"garment", "shirt.obj"},
          {"summary", {{"frames", 3}, {"clean", 2}, {"penetrating", 1}, {"too_close", 0}, {"undecided", 0}}},
          {"frames", {verify_frame("rest", "clean", 0, 0, 0), verify_frame("0", "penetrating", 2, 5, 0.0042),
                      verify_frame("1", "clean", 0, 0, 0)}}};
}

}  // namespace

TEST_CASE("tryon verify's report gets its own page: banner, every frame's counts and depth", "[report]") {
  json r = verify_report();
  REQUIRE(tryon::report::is_verify_report(r));
  const std::string html = tryon::report::report_html(r, {});
  CHECK(tryon::test::page_status(html) == "penetrating");
  CHECK(html.find("4.2 mm") != std::string::npos);  // the deepest inside vertex
  const std::set<std::string> shown = tryon::test::check_report_html_fields(r, html, nullptr);
  for (int k = 0; k < 3; ++k)
    for (const char* f : {"frame", "status", "counts/inside_vertices", "counts/intersecting_pairs"}) {
      const std::string key = "/frames/" + std::to_string(k) + "/" + f;
      INFO(key);
      CHECK(shown.count(key) == 1);
    }
  for (const char* key : {"/summary/clean", "/summary/penetrating", "/summary/frames", "/body", "/garment"}) {
    INFO(key);
    CHECK(shown.count(key) == 1);
  }
  // A penetrating frame shows no clearance; clean ones do.
  CHECK(shown.count("/frames/1/clearance/min") == 0);
  CHECK(shown.count("/frames/2/clearance/min") == 1);

  r["summary"].update({{"clean", 3}, {"penetrating", 0}});
  r["frames"][1] = verify_frame("0", "clean", 0, 0, 0);
  CHECK(tryon::test::page_status(tryon::report::report_html(r, {})) == "clean");
  r["interval_summary"] = {{"checked", 2}, {"clean", 1}, {"penetrating", 1}, {"undecided", 0}};
  CHECK(tryon::test::page_status(tryon::report::report_html(r, {})) == "penetrating");
  r["interval_summary"] = {{"checked", 2}, {"clean", 2}, {"penetrating", 0}, {"undecided", 0}};
  r["summary"].update({{"clean", 2}, {"undecided", 1}});
  r["frames"][1]["status"] = "undecided";
  CHECK(tryon::test::page_status(tryon::report::report_html(r, {})) == "undecided");
  // Only too close: not green, and said so.
  r["summary"].update({{"undecided", 0}, {"too_close", 1}});
  r["frames"][1]["status"] = "too_close";
  const std::string close = tryon::report::report_html(r, {});
  CHECK(tryon::test::page_status(close) == "penetrating");
  CHECK(close.find("Too close: 1 of 3 frames") != std::string::npos);
  // A summary that says clean over a penetrating frame (an edited report) is never shown clean.
  r["summary"].update({{"clean", 3}, {"too_close", 0}});
  r["frames"][1]["status"] = "penetrating";
  const std::string edited = tryon::report::report_html(r, {});
  CHECK(tryon::test::page_status(edited) == "undecided");
  CHECK(edited.find("does not match its frames") != std::string::npos);
}
