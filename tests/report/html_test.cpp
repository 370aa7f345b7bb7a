// HTML building blocks: escaping, base64, SVG plots, tables.
#include "support/test_support.h"

#include "tryon/core/errors.h"
#include "tryon/report/html.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <regex>
#include <sstream>

using namespace tryon;

namespace {
std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (auto p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}
}  // namespace

TEST_CASE("html_escape replaces the five special characters", "[report][html]") {
  REQUIRE(report::html_escape("a<b>&\"c'") == "a&lt;b&gt;&amp;&quot;c&#39;");
  REQUIRE(report::html_escape("plain text") == "plain text");
  REQUIRE(report::html_escape("&amp;") == "&amp;amp;");
}

TEST_CASE("base64 matches RFC 4648 test vectors", "[report][html]") {
  // RFC 4648 section 10.
  REQUIRE(report::base64_encode("") == "");
  REQUIRE(report::base64_encode("f") == "Zg==");
  REQUIRE(report::base64_encode("fo") == "Zm8=");
  REQUIRE(report::base64_encode("foo") == "Zm9v");
  REQUIRE(report::base64_encode("foob") == "Zm9vYg==");
  REQUIRE(report::base64_encode("fooba") == "Zm9vYmE=");
  REQUIRE(report::base64_encode("foobar") == "Zm9vYmFy");
  REQUIRE(report::base64_encode(std::string("\xff\x00\xfe", 3)) == "/wD+");
  // Longer than one piece given to OpenSSL (3 MiB), patterned so that a
  // piece read from the wrong place shows: against RFC 4648 written out here.
  std::string bytes((3u << 20) + 2, '\0');
  for (std::size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<char>((i * 7919u + i / 65536u) & 0xFFu);
  static constexpr char alphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string expected;
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const std::size_t n = std::min<std::size_t>(3, bytes.size() - i);
    std::uint32_t v = 0;
    for (std::size_t k = 0; k < 3; ++k) v = (v << 8) | (k < n ? static_cast<unsigned char>(bytes[i + k]) : 0u);
    for (std::size_t k = 0; k < 4; ++k) expected += k <= n ? alphabet[(v >> (18 - 6 * k)) & 63u] : '=';
  }
  REQUIRE(report::base64_encode(bytes) == expected);
  const std::string png("\x89PNG\r\n\x1a\n....", 12);
  REQUIRE(report::png_data_uri(png).rfind("data:image/png;base64,iVBORw0KGg", 0) == 0);
  REQUIRE_THROWS_AS(report::png_data_uri("GIF89a"), InvalidInput);
}

TEST_CASE("format_number prints integers plainly and others with 6 digits", "[report][html]") {
  REQUIRE(report::format_number(12) == "12");
  REQUIRE(report::format_number(-0.0) == "0");
  REQUIRE(report::format_number(0.0012345678) == "0.00123457");
  REQUIRE(report::format_number(1.5e-7) == "1.5e-07");
  REQUIRE(report::format_number(std::numeric_limits<double>::quiet_NaN()) == "n/a");
}

TEST_CASE("svg_line_plot draws one polyline per finite run with nice ticks", "[report][html]") {
  report::LinePlot p;
  p.title = "inside <vertices>";
  p.x_label = "time (s)";
  p.y_label = "count";
  p.x = {0, 1, 2, 3, 4, 5};
  const double nan = std::numeric_limits<double>::quiet_NaN();
  p.series.push_back({"a", {0, 3, 7, nan, 2, 1}, "#ff0000"});
  p.series.push_back({"b", {1, 1, 1, 1, 1, 1}, "#0000ff"});
  p.field = "/frames/*/a";
  const std::string svg = report::svg_line_plot(p);
  REQUIRE(svg.rfind("<svg xmlns=\"http://www.w3.org/2000/svg\"", 0) == 0);
  REQUIRE(count(svg, "<polyline") == 3);  // a: two runs split at the gap, b: one
  REQUIRE(svg.find("inside &lt;vertices&gt;") != std::string::npos);
  REQUIRE(svg.find("data-field=\"/frames/*/a\"") != std::string::npos);
  // Y axis from 0 to 8 (next multiple of the step 2 above 7).
  REQUIRE(svg.find(">8</text>") != std::string::npos);
  REQUIRE(svg.find(">0</text>") != std::string::npos);
  // Every point lies inside the plot rectangle.
  const std::regex points("points=\"([^\"]*)\"");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), points); it != std::sregex_iterator(); ++it) {
    std::istringstream in((*it)[1].str());
    double x, y;
    char comma;
    while (in >> x >> comma >> y) {
      REQUIRE(x >= 64 - 1e-9);
      REQUIRE(x <= 640 - 12 + 1e-9);
      REQUIRE(y >= 28 - 1e-9);
      REQUIRE(y <= 220 - 40 + 1e-9);
    }
  }
  p.series[0].y.pop_back();
  REQUIRE_THROWS_AS(report::svg_line_plot(p), InvalidInput);
}

TEST_CASE("html_table escapes headers and tags cells with their field", "[report][html]") {
  const std::string t = report::html_table({"a&b", "c"}, {{{"1", "/x/0"}, {"<i>x</i>", ""}}});
  REQUIRE(t.find("<th>a&amp;b</th>") != std::string::npos);
  REQUIRE(t.find("<td data-field=\"/x/0\">1</td>") != std::string::npos);
  REQUIRE(t.find("<td><i>x</i></td>") != std::string::npos);
}
