// The one JUnit writer (issue 26): counts from the cases, optional parts
// left out, and any message gives a file that an XML parser reads back.
#include "report/report_checks.h"
#include "support/test_support.h"

#include "tryon/core/junit.h"

#include <catch2/catch.hpp>

using namespace tryon;

TEST_CASE("junit: counts come from the cases, absent parts are left out, every message parses", "[core][junit]") {
  junit::TestSuite suite;
  suite.name = "tryon.verify.shirt <1>";
  suite.cases.push_back({"c", "frame 0", 0.25, junit::Outcome::Passed, "", "", "", ""});
  suite.cases.push_back({"c", "frame 1", std::nullopt, junit::Outcome::Failure, "penetrating",
                         "3 inside & \"deep\"\x01\x1b", "", ""});
  suite.cases.push_back({"c", "job 'x'", std::nullopt, junit::Outcome::Error, "", "failed", "bad <mesh>\ttab", "raw: 2"});
  suite.cases.push_back({"c", "job y", std::nullopt, junit::Outcome::Passed, "", "", "", "final: clean"});
  // Bytes of a damaged file quoted in a message: not UTF-8, or characters XML forbids.
  suite.cases.push_back({"c", "caf\xc3\xa9 \xe2\x82\xac", std::nullopt, junit::Outcome::Error, "",
                         "read 'x\xff\xc3(\xed\xa0\x80\xef\xbf\xbf\xf0\x9f\x98\x80'", "", ""});
  const std::string xml = junit::to_xml(suite);
  CHECK_THAT(xml, Catch::Contains("tests=\"5\" failures=\"1\" errors=\"2\">"));
  // Well-formed characters are kept as they are; each bad byte becomes one U+FFFD.
  CHECK_THAT(xml, Catch::Contains("name=\"caf\xc3\xa9 \xe2\x82\xac\""));
  CHECK_THAT(xml, Catch::Contains("message=\"read &apos;x&#xFFFD;&#xFFFD;(&#xFFFD;&#xFFFD;&#xFFFD;&#xFFFD;&#xFFFD;&#xFFFD;"
                                  "\xf0\x9f\x98\x80&apos;\"/>"));
  CHECK_THAT(xml, Catch::Contains("<testcase classname=\"c\" name=\"frame 0\" time=\"0.25\"/>"));
  CHECK_THAT(xml, Catch::Contains("<failure type=\"penetrating\" message=\"3 inside &amp; &quot;deep&quot;&#xFFFD;&#xFFFD;\"/>"));
  CHECK_THAT(xml, Catch::Contains("<error message=\"failed\">bad &lt;mesh&gt;\ttab</error>"));
  CHECK_THAT(xml, Catch::Contains("name=\"job y\">\n      <system-out>final: clean</system-out>\n    </testcase>"));
  std::size_t times = 0;  // frame 0's only: the suite and the other cases have none
  for (auto p = xml.find("time="); p != std::string::npos; p = xml.find("time=", p + 1)) ++times;
  CHECK(times == 1);
  CHECK(xml.find("<testsuite name=\"tryon.verify.shirt &lt;1&gt;\" tests") != std::string::npos);

  // An XML parser (Python's expat) reads it back, with the counts and names.
  test::ScratchDir dir;
  test::write_text(dir / "r.xml", xml);
  const auto [rc, out] = test::run_shell(
      "python3 -c \"import sys, xml.etree.ElementTree as E; s = E.parse(sys.argv[1]).getroot()[0]; "
      "print(s.get('tests'), s.get('failures'), s.get('errors'), [c.get('name') for c in s])\" " +
      test::shell_quote((dir / "r.xml").string()));
  INFO(out);
  REQUIRE(rc == 0);
  CHECK_THAT(out, Catch::Contains("5 1 2 ['frame 0', 'frame 1', \"job 'x'\", 'job y', 'caf\xc3\xa9 \xe2\x82\xac']"));
}
