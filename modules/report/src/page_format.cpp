#include "page_format.h"

#include "tryon/core/number_text.h"
#include "tryon/report/report_html.h"

#include <cmath>
#include <cstdio>
#include <limits>

namespace tryon::report::internal {

using nlohmann::json;

const json& member(const json& j, const char* key) {
  static const json null_value;
  return j.is_object() && j.contains(key) ? j[key] : null_value;
}
double number(const json& j, const char* key) {
  const json& v = member(j, key);
  return v.is_number() ? v.get<double>() : std::numeric_limits<double>::quiet_NaN();
}
long long count(const json& j, const char* key) {
  const json& v = member(j, key);
  return v.is_number() ? v.get<long long>() : 0;
}
std::string text(const json& j, const char* key) {
  const json& v = member(j, key);
  return v.is_string() ? v.get<std::string>() : "";
}

std::string grouped(long long n) {
  std::string digits = std::to_string(n < 0 ? -n : n), out;
  for (std::size_t i = 0; i < digits.size(); ++i) {
    if (i > 0 && (digits.size() - i) % 3 == 0) out += ',';
    out += digits[i];
  }
  return n < 0 ? "-" + out : out;
}

std::string fixed(double v, int decimals) { return std::isfinite(v) ? fixed_text(v, decimals) : "n/a"; }

// Millimetres with the digits a person reads: 0.04 mm, 1.3 mm, 27 mm.
std::string mm(double metres) {
  if (!std::isfinite(metres)) return "n/a";
  const double v = metres * 1000;
  return fixed(v, std::abs(v) < 1 ? 2 : std::abs(v) < 100 ? 1 : 0) + " mm";
}

std::string duration(double ms) {
  if (!std::isfinite(ms)) return "n/a";
  if (ms < 10) return fixed(ms, 1) + " ms";
  if (ms < 1000) return fixed(ms, 0) + " ms";
  return fixed(ms / 1000, ms < 100000 ? 1 : 0) + " s";
}

// A shown value with the JSON pointer it comes from (and the value itself
// when it is shown formatted): the tests read the page back against the JSON.
std::string field(const json& report, const std::string& shown, const std::string& pointer) {
  const json::json_pointer p(pointer);
  if (!report.contains(p)) return html_escape(shown);  // an older report without the field: shown, not tied
  std::string out = "<span data-field=\"" + html_escape(pointer) + "\"";
  if (report.contains(p) && report_value_text(report.at(p)) != shown)
    out += " data-value=\"" + html_escape(report_value_text(report.at(p))) + "\"";
  return out + ">" + html_escape(shown) + "</span>";
}

// A table cell showing report.at(pointer) as `shown` (numbers right-aligned).
TableCell cell(const json& report, const std::string& pointer, const std::string& shown, bool numeric) {
  const json::json_pointer p(pointer);
  if (!report.contains(p)) return {html_escape(shown), "", numeric};
  const std::string value = report_value_text(report.at(p));
  return {html_escape(shown), pointer, numeric, value == shown ? "" : value};
}

}  // namespace tryon::report::internal
