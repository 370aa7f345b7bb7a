#include "tryon/core/junit.h"

#include <cstdint>
#include <sstream>

namespace tryon::junit {

namespace {

// The length of the well-formed UTF-8 sequence at text[i] that encodes a
// character XML 1.0 allows (not a surrogate, U+FFFE or U+FFFF), else 0.
std::size_t allowed_utf8_sequence(const std::string& text, std::size_t i) {
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(text[k]); };
  const unsigned char b0 = byte(i);
  std::size_t n;
  std::uint32_t c;
  if (b0 >= 0xC2 && b0 <= 0xDF) n = 2, c = b0 & 0x1Fu;
  else if (b0 >= 0xE0 && b0 <= 0xEF) n = 3, c = b0 & 0x0Fu;
  else if (b0 >= 0xF0 && b0 <= 0xF4) n = 4, c = b0 & 0x07u;
  else return 0;
  if (i + n > text.size()) return 0;
  for (std::size_t k = 1; k < n; ++k) {
    if ((byte(i + k) & 0xC0u) != 0x80u) return 0;
    c = (c << 6) | (byte(i + k) & 0x3Fu);
  }
  const bool shortest = (n == 3 && c >= 0x800) || (n == 4 && c >= 0x10000 && c <= 0x10FFFF) || n == 2;
  const bool allowed = !(c >= 0xD800 && c <= 0xDFFF) && c != 0xFFFE && c != 0xFFFF;
  return shortest && allowed ? n : 0;
}

}  // namespace

std::string xml_escape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size();) {
    const char c = text[i];
    const auto u = static_cast<unsigned char>(c);
    if (u >= 0x80) {  // UTF-8 as it is when well formed and allowed, else one U+FFFD per bad byte
      const std::size_t n = allowed_utf8_sequence(text, i);
      if (n > 0) {
        out.append(text, i, n);
        i += n;
      } else {
        out += "&#xFFFD;";
        ++i;
      }
      continue;
    }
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
    ++i;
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
