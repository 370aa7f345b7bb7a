#include "tryon/core/junit.h"

#include <sstream>

namespace tryon::junit {

std::string xml_escape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    const auto u = static_cast<unsigned char>(c);
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default:
        if (u < 0x20 && c != '\t' && c != '\n' && c != '\r')
          out += "&#xFFFD;";
        else
          out += c;
    }
  }
  return out;
}

namespace {

void write_case(std::ostringstream& x, const TestCase& c) {
  x << "    <testcase classname=\"" << xml_escape(c.classname) << "\" name=\"" << xml_escape(c.name) << "\"";
  if (c.time_s) x << " time=\"" << *c.time_s << "\"";
  if (c.outcome == Outcome::Passed && c.system_out.empty()) {
    x << "/>\n";
    return;
  }
  x << ">\n";
  if (c.outcome != Outcome::Passed) {
    const char* tag = c.outcome == Outcome::Failure ? "failure" : "error";
    x << "      <" << tag;
    if (!c.type.empty()) x << " type=\"" << xml_escape(c.type) << "\"";
    x << " message=\"" << xml_escape(c.message) << "\"";
    if (c.text.empty())
      x << "/>\n";
    else
      x << ">" << xml_escape(c.text) << "</" << tag << ">\n";
  }
  if (!c.system_out.empty()) x << "      <system-out>" << xml_escape(c.system_out) << "</system-out>\n";
  x << "    </testcase>\n";
}

}  // namespace

std::string to_xml(const TestSuite& suite) {
  int failures = 0, errors = 0;
  for (const TestCase& c : suite.cases) {
    failures += c.outcome == Outcome::Failure;
    errors += c.outcome == Outcome::Error;
  }
  std::ostringstream x;
  x << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuites>\n";
  x << "  <testsuite name=\"" << xml_escape(suite.name) << "\" tests=\"" << suite.cases.size() << "\" failures=\""
    << failures << "\" errors=\"" << errors << "\"";
  if (suite.time_s) x << " time=\"" << *suite.time_s << "\"";
  x << ">\n";
  for (const TestCase& c : suite.cases) write_case(x, c);
  x << "  </testsuite>\n</testsuites>\n";
  return x.str();
}

}  // namespace tryon::junit
