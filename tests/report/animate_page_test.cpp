// The animate page's verdict banner and its care with what a report lacks
// (issue 22): never green unless the run is clean on every frame, the right
// status for undecided and unresolved runs, old reports described as old,
// and names that cannot break out of the embedded script.
#include "report/report_checks.h"
#include "support/test_support.h"

#include "tryon/report/animate_page.h"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <string>

using nlohmann::json;

namespace {

json frame(int k, bool clean, const std::string& status = "clean") {
  return {{"frame", k},
          {"time", 0.1 * k},
          {"verified", true},
          {"clean", clean},
          {"inside_vertices", clean ? 0 : 3},
          {"intersecting_pairs", 0},
          {"max_depth_m", clean ? 0.0 : 0.002},
          {"min_clearance", clean ? json(0.004) : json(nullptr)},
          {"garments", {{{"garment", "suit"}, {"status", status}, {"inside_vertices", clean ? 0 : 3},
                         {"intersecting_pairs", 0}, {"touching_or_too_close_vertices", 0}}}}};
}

// A report of three verified frames, all clean, that each case changes.
json clean_report() {
  json r = {{"config", {{"motion", json::object()}}},
            {"verdict",
             {{"all_clean", true},
              {"frames_verified", 3},
              {"frames_clean", 3},
              {"frames_penetrating", 0},
              {"frames_undecided", 0},
              {"rest_pose", {{{"garment", "suit"}, {"status", "clean"}}}},
              {"intervals", {{"mode", "on"}, {"checked", 2}, {"clean", 2}, {"penetrating", 0}, {"undecided", 0},
                             {"unchecked", 0}}}}},
            {"frames", {frame(0, true), frame(1, true), frame(2, true)}},
            {"events", json::array()},
            {"viewer", nullptr}};
  return r;
}

std::string status_of(const json& report) {
  return tryon::test::page_status(tryon::report::animate_report_html(report, {}));
}

}  // namespace

TEST_CASE("The animate page's banner: green only for a run clean on every frame", "[report]") {
  json r = clean_report();
  REQUIRE(tryon::report::is_animate_report(r));
  CHECK(status_of(r) == "clean");

  SECTION("frames not verified (verify.every_frame off) are never shown clean") {
    r["frames"].push_back({{"frame", 3}, {"time", 0.3}, {"verified", false}, {"clean", nullptr}});
    CHECK(status_of(r) == "undecided");
  }
  SECTION("penetrating frames the contact response left are unresolved") {
    r["verdict"].update({{"all_clean", false}, {"frames_clean", 1}, {"frames_penetrating", 2}, {"frames_unresolved", 2}});
    r["frames"][1] = frame(1, false, "penetrating");
    r["frames"][2] = frame(2, false, "penetrating");
    CHECK(status_of(r) == "unresolved");
  }
  SECTION("undecided frames are undecided, even when the pipeline counts them unresolved") {
    r["verdict"].update({{"all_clean", false}, {"frames_clean", 2}, {"frames_undecided", 1}, {"frames_unresolved", 1}});
    r["frames"][1] = frame(1, false, "undecided");
    CHECK(status_of(r) == "undecided");
  }
  SECTION("an undecided rest pose is undecided, a penetrating one penetrating") {
    r["verdict"]["all_clean"] = false;
    r["verdict"]["rest_pose"][0]["status"] = "undecided";
    CHECK(status_of(r) == "undecided");
    r["verdict"]["rest_pose"][0]["status"] = "penetrating";
    CHECK(status_of(r) == "penetrating");
  }
  SECTION("a penetrating interval between clean frames is penetrating") {
    r["verdict"]["all_clean"] = false;
    r["verdict"]["intervals"].update({{"clean", 1}, {"penetrating", 1}});
    CHECK(status_of(r) == "penetrating");
  }
  SECTION("unchecked intervals are named in a clean headline") {
    r["verdict"]["intervals"].update({{"checked", 1}, {"clean", 1}, {"unchecked", 1}});
    const std::string html = tryon::report::animate_report_html(r, {});
    CHECK(status_of(r) == "clean");
    CHECK(html.find("1 intervals between frames not proven") != std::string::npos);
  }
}

TEST_CASE("The animate page's frames table gives each frame's verdict in the pipeline's words", "[report]") {
  json r = clean_report();
  r["verdict"].update({{"all_clean", false}, {"frames_clean", 0}, {"frames_penetrating", 2}, {"frames_undecided", 1},
                       {"frames_unresolved", 3}});
  // Frame 0 as the pipeline writes it now: its own status, shown and tied
  // to its field. Frames 1 and 2 as an older report.json has them: the
  // same rule on the page (no violation found: undecided, even when the
  // contact response counted it unresolved; a violation left: unresolved).
  r["frames"][0] = frame(0, false, "penetrating");
  r["frames"][0].update({{"unresolved", true}, {"status", "unresolved"}});
  r["frames"][1] = frame(1, false, "undecided");
  r["frames"][1]["unresolved"] = true;
  r["frames"][2] = frame(2, false, "penetrating");
  r["frames"][2]["unresolved"] = true;
  const std::string html = tryon::report::animate_report_html(r, {});
  CHECK(html.find("data-field=\"/frames/0/status\">unresolved</td>") != std::string::npos);
  auto row = [&](int k) {
    const auto at = html.find("<tr data-frame=\"" + std::to_string(k) + "\"");
    REQUIRE(at != std::string::npos);
    return html.substr(at, html.find("</tr>", at) - at);
  };
  CHECK(row(1).find(">undecided</td>") != std::string::npos);
  CHECK(row(1).find(">unresolved</td>") == std::string::npos);
  CHECK(row(2).find(">unresolved</td>") != std::string::npos);
}

TEST_CASE("The animate page says what an older report.json lacks, and names cannot break its script", "[report]") {
  json r = clean_report();
  r["verdict"].update({{"all_clean", false}, {"frames_clean", 2}, {"frames_penetrating", 1}});
  r["frames"][1] = frame(1, false, "penetrating");
  for (json& f : r["frames"]) f.erase("max_depth_m");
  r.erase("events");
  r.erase("viewer");
  const std::string html = tryon::report::animate_report_html(r, {});
  CHECK(html.find("did not record them") != std::string::npos);
  CHECK(html.find("did not group violations into events") != std::string::npos);
  CHECK(html.find("written by a tryon without the viewer") != std::string::npos);
  CHECK(html.find("No violation in the frames") == std::string::npos);

  // The viewer's metadata in its <script> element has no '<' left.
  json v = clean_report();
  v["viewer"] = {{"file", "viewer.bin"}, {"subset", "every verified frame"}, {"bytes", 10},
                 {"meshes", {{{"name", "</script><!--<script>"}}}}};
  const std::string page = tryon::report::animate_report_html(v, [](const std::string&) { return std::string("x"); });
  const auto meta = page.find("id=\"tryon-viewer-meta\">");
  if (meta != std::string::npos) {  // a build with the viewer
    const auto end = page.find("</script>", meta);
    const std::string body = page.substr(meta + 23, end - meta - 23);
    CHECK(body.find('<') == std::string::npos);
    CHECK(body.find("\\u003c/script>") != std::string::npos);
  } else {
    tryon::test::skip_test("this build has no viewer: the script escaping is not exercised");
  }
}
