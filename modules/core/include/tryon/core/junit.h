#pragma once
// JUnit XML, the test-report format CI dashboards read (Jenkins, GitLab,
// GitHub's test reporters): one writer for `tryon verify --junit` (a test
// case per frame and per interval) and the batch's junit.xml (one per job).
//
// Written as
//   <?xml version="1.0" encoding="UTF-8"?>
//   <testsuites>
//     <testsuite name="..." tests="N" failures="F" errors="E" time="T">
//       <testcase classname="..." name="..." time="t"/>
//       <testcase classname="..." name="...">
//         <failure type="..." message="...">text</failure>
//         <system-out>...</system-out>
//       </testcase>
//     </testsuite>
//   </testsuites>
// with the counts taken from the cases. A time, a type or a text that is
// absent is left out, so a file without times compares byte for byte.
#include <optional>
#include <string>
#include <vector>

namespace tryon::junit {

/// Failure: the thing tested is wrong (a frame penetrates). Error: it could
/// not be decided (an undecided frame, a job that failed to run).
enum class Outcome { Passed, Failure, Error };

struct TestCase {
  std::string classname;
  std::string name;
  std::optional<double> time_s;
  Outcome outcome = Outcome::Passed;
  std::string type;        ///< the failure's or error's type attribute; empty: none
  std::string message;     ///< its message attribute
  std::string text;        ///< its element text; empty: an empty element
  std::string system_out;  ///< empty: no <system-out>
};

struct TestSuite {
  std::string name;
  std::optional<double> time_s;
  std::vector<TestCase> cases;
};

/// The document for one suite.
std::string to_xml(const TestSuite& suite);

/// Text for an XML attribute or element: & < > " ' as entities; characters
/// XML 1.0 forbids (controls other than tab, newline and carriage return,
/// U+FFFE, U+FFFF) and bytes that are not well-formed UTF-8 (a damaged
/// file's bytes quoted in a message) as U+FFFD, so any message gives a file
/// that parses.
std::string xml_escape(const std::string& text);

}  // namespace tryon::junit
