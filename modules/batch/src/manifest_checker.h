#pragma once
// The manifest's checker (docs/batch.md, "Manifest"): it reads values of the
// parsed manifest and collects every problem instead of stopping at the
// first, each named by the manifest line and the JSON pointer of the value
// ("batch.json:14: /bodies/2/parameters/height: expected a finite number").
#include "tryon/core/checksum.h"
#include "tryon/core/json_file.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace tryon::batch {

class ManifestChecker {
 public:
  ManifestChecker(const std::string& name, std::map<std::string, int> lines, std::filesystem::path base)
      : name_(name), lines_(std::move(lines)), base_(std::move(base)) {}

  void problem(const std::string& pointer, const std::string& what) {
    // The line of the value itself, else of the closest enclosing value.
    const int line = json_line_of(lines_, pointer);
    problems_.push_back(name_ + (line > 0 ? ":" + std::to_string(line) : "") + ": " +
                        (pointer.empty() ? "(top level)" : pointer) + ": " + what);
  }
  const std::vector<std::string>& problems() const { return problems_; }

  // Unknown keys are reported; returns false if `j` is not an object.
  bool check_object(const nlohmann::ordered_json& j, const std::string& at, const std::set<std::string>& allowed) {
    if (!j.is_object()) {
      problem(at, std::string("expected an object, found ") + j.type_name());
      return false;
    }
    for (const auto& [k, v] : j.items()) {
      if (allowed.count(k)) continue;
      std::string list;
      for (const std::string& a : allowed) list += (list.empty() ? "" : ", ") + a;
      problem(at + "/" + json_pointer_token(k), "unknown key \"" + k + "\" (accepted here: " + list + ")");
    }
    return true;
  }

  std::optional<double> number(const nlohmann::ordered_json& j, const std::string& key, const std::string& at) {
    if (!j.contains(key)) return std::nullopt;
    const nlohmann::ordered_json& v = j.at(key);
    if (!v.is_number() || !std::isfinite(v.get<double>())) {
      problem(at + "/" + key, std::string("expected a finite number, found ") + v.type_name());
      return std::nullopt;
    }
    return v.get<double>();
  }
  std::optional<long long> integer(const nlohmann::ordered_json& j, const std::string& key, const std::string& at, long long lo,
                                   long long hi) {
    if (!j.contains(key)) return std::nullopt;
    const nlohmann::ordered_json& v = j.at(key);
    if (!v.is_number_integer()) {
      problem(at + "/" + key, std::string("expected an integer, found ") + v.type_name());
      return std::nullopt;
    }
    const long long x = v.get<long long>();
    if (x < lo || x > hi) {
      problem(at + "/" + key, std::to_string(x) + " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
      return std::nullopt;
    }
    return x;
  }
  std::optional<std::string> string(const nlohmann::ordered_json& j, const std::string& key, const std::string& at) {
    if (!j.contains(key)) return std::nullopt;
    const nlohmann::ordered_json& v = j.at(key);
    if (!v.is_string()) {
      problem(at + "/" + key, std::string("expected a string, found ") + v.type_name());
      return std::nullopt;
    }
    return v.get<std::string>();
  }
  std::vector<std::string> strings(const nlohmann::ordered_json& j, const std::string& key, const std::string& at) {
    std::vector<std::string> out;
    if (!j.contains(key)) return out;
    const nlohmann::ordered_json& v = j.at(key);
    if (!v.is_array()) {
      problem(at + "/" + key, "expected an array of strings");
      return out;
    }
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (!v[i].is_string()) problem(at + "/" + key + "/" + std::to_string(i), "expected a string");
      else out.push_back(v[i].get<std::string>());
    }
    return out;
  }

  // An id: non-empty, letters, digits, '.', '_', '-' (it appears in reports and logs).
  std::optional<std::string> id(const nlohmann::ordered_json& j, const std::string& at) {
    if (!j.contains("id")) {
      problem(at, "missing \"id\"");
      return std::nullopt;
    }
    const auto s = string(j, "id", at);
    if (!s) return std::nullopt;
    const bool ok = !s->empty() && std::all_of(s->begin(), s->end(), [](char c) {
      return std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-';
    });
    if (!ok) {
      problem(at + "/id", "\"" + *s + "\" is not a valid id (letters, digits, '.', '_', '-')");
      return std::nullopt;
    }
    return s;
  }

  // An existing input file: absolute path and checksum.
  std::optional<std::pair<std::string, std::string>> input_file(const nlohmann::ordered_json& j, const std::string& at) {
    const auto f = string(j, "file", at);
    if (!f) return std::nullopt;
    std::filesystem::path p = *f;
    if (p.is_relative()) p = base_ / p;
    std::error_code ec;
    if (!std::filesystem::is_regular_file(p, ec)) {
      problem(at + "/file", "file " + p.string() + " does not exist" + (std::filesystem::exists(p, ec) ? " as a regular file" : ""));
      return std::nullopt;
    }
    p = std::filesystem::weakly_canonical(p);
    try {
      return std::make_pair(p.string(), file_sha256(p));
    } catch (const std::exception& e) {
      problem(at + "/file", e.what());
      return std::nullopt;
    }
  }

  const std::filesystem::path& base() const { return base_; }

  // Every id an entry declares (valid entry or not), for the duplicate check.
  void declare(const std::string& list, const std::string& id, const std::string& at) {
    const auto [it, inserted] = declared_[list].emplace(id, at);
    if (!inserted) problem(at, "duplicate " + list + " id \"" + id + "\" (also at " + it->second + ")");
  }

 private:
  std::string name_;
  std::map<std::string, int> lines_;
  std::filesystem::path base_;
  std::vector<std::string> problems_;
  std::map<std::string, std::map<std::string, std::string>> declared_;
};

}  // namespace tryon::batch
