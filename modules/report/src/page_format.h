#pragma once
// Formatting shared by the report pages (animate and verify): values read
// from report JSON with a fallback, numbers as a person reads them (1,128;
// 4.2 mm; 3.1 s), and shown values tied to their JSON pointers. Internal to
// the report module.
#include "tryon/report/html.h"

#include <nlohmann/json.hpp>

#include <string>

namespace tryon::report::internal {

/// j[key], or null when j is not an object or has no such key.
const nlohmann::json& member(const nlohmann::json& j, const char* key);
/// j[key] as a number: NaN, 0 or "" when it is absent or of another type.
double number(const nlohmann::json& j, const char* key);
long long count(const nlohmann::json& j, const char* key);
std::string text(const nlohmann::json& j, const char* key);

std::string grouped(long long n);          ///< 1128 -> "1,128"
std::string fixed(double v, int decimals);  ///< "n/a" when not finite
std::string mm(double metres);              ///< "0.04 mm", "1.3 mm", "27 mm"
std::string duration(double ms);            ///< "3.2 ms", "412 ms", "3.1 s"

/// <span data-field="pointer">shown</span>, with data-value holding
/// report_value_text of the value when `shown` formats it.
std::string field(const nlohmann::json& report, const std::string& shown, const std::string& pointer);

/// A table cell showing report.at(pointer) as `shown`, tied to it the same way.
TableCell cell(const nlohmann::json& report, const std::string& pointer, const std::string& shown, bool numeric = true);

}  // namespace tryon::report::internal
