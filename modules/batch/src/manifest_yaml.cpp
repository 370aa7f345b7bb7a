#include "manifest_yaml.h"

#include "tryon/core/errors.h"
#include "tryon/core/json_file.h"

#include <yaml.h>

#include <cmath>
#include <memory>
#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <functional>
#include <vector>

namespace tryon::batch::internal {

namespace {
using ojson = nlohmann::ordered_json;

bool is_digit(char c) { return c >= '0' && c <= '9'; }

// YAML 1.2 core schema: [-+]?[0-9]+ (an integer).
bool is_integer_literal(const std::string& s) {
  const std::size_t start = (!s.empty() && (s[0] == '-' || s[0] == '+')) ? 1 : 0;
  if (start == s.size()) return false;
  return std::all_of(s.begin() + static_cast<std::ptrdiff_t>(start), s.end(), is_digit);
}

// YAML 1.2 core schema: [-+]?(\.[0-9]+|[0-9]+(\.[0-9]*)?)([eE][-+]?[0-9]+)?
// Scanned by hand: std::regex recurses once per character and overflows the
// stack on long scalars.
bool is_float_literal(const std::string& s) {
  std::size_t i = (!s.empty() && (s[0] == '-' || s[0] == '+')) ? 1 : 0;
  auto digits = [&] {
    const std::size_t from = i;
    while (i < s.size() && is_digit(s[i])) ++i;
    return i - from;
  };
  const std::size_t integer_digits = digits();
  std::size_t fraction_digits = 0;
  if (i < s.size() && s[i] == '.') {
    ++i;
    fraction_digits = digits();
  }
  if (integer_digits == 0 && fraction_digits == 0) return false;
  if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    if (i < s.size() && (s[i] == '-' || s[i] == '+')) ++i;
    if (digits() == 0) return false;
  }
  return i == s.size();
}

// YAML 1.2 core schema for plain scalars. A number must be a finite double
// (1e400 is refused, not made infinite); an integer beyond 64 bits is one.
ojson plain_scalar(const std::string& s, const std::function<void(const std::string&)>& fail) {
  if (s.empty() || s == "~" || s == "null" || s == "Null" || s == "NULL") return nullptr;
  if (s == "true" || s == "True" || s == "TRUE") return true;
  if (s == "false" || s == "False" || s == "FALSE") return false;
  const bool integer = is_integer_literal(s);
  if (!integer && !is_float_literal(s)) return s;
  errno = 0;
  if (integer) {
    const long long v = std::strtoll(s.c_str(), nullptr, 10);
    if (errno == 0) return v;
    errno = 0;
  }
  const double v = std::strtod(s.c_str(), nullptr);
  if (errno == ERANGE && !std::isfinite(v))
    fail("the number " + s.substr(0, 40) + (s.size() > 40 ? "..." : "") + " is outside the range of a double");
  return v;
}

struct Level {
  bool is_mapping;
  std::string pointer;
  ojson value;
  std::size_t index = 0;
  bool has_key = false;
  std::string key;
  std::size_t start_line = 0;
  std::size_t key_line = 0;
};

}  // namespace

ojson yaml_to_json(const std::string& text, const std::string& name, std::map<std::string, int>& lines) {
  yaml_parser_t parser;
  if (!yaml_parser_initialize(&parser)) throw InvalidInput(name + ": cannot initialise the YAML parser");
  const std::unique_ptr<yaml_parser_t, decltype(&yaml_parser_delete)> guard(&parser, &yaml_parser_delete);
  yaml_parser_set_input_string(&parser, reinterpret_cast<const unsigned char*>(text.data()), text.size());
  std::vector<Level> stack;
  ojson root;
  bool have_root = false;
  int documents = 0;
  auto fail = [&](std::size_t line, const std::string& what) -> void {
    throw InvalidInput(name + ":" + std::to_string(line + 1) + ": " + what);
  };
  // Where the next value goes; returns its pointer, or fails on a bad key.
  auto place = [&](ojson value, std::size_t line, bool is_key_candidate) -> bool {
    if (stack.empty()) {
      root = std::move(value);
      have_root = true;
      lines.emplace("", static_cast<int>(line + 1));
      return false;
    }
    Level& top = stack.back();
    if (top.is_mapping && !top.has_key) {
      if (!is_key_candidate || !value.is_string()) fail(line, "a mapping key must be a plain string");
      top.key = value.get<std::string>();
      // The duplicate test searches the ordered members: bounded as in JSON.
      if (top.value.size() >= kMaxJsonObjectMembers)
        fail(line, "a mapping with more than " + std::to_string(kMaxJsonObjectMembers) + " keys");
      if (top.value.contains(top.key)) fail(line, "duplicate key \"" + top.key + "\"");
      top.has_key = true;
      top.key_line = line;
      return false;
    }
    const std::string pointer =
        top.pointer + "/" + (top.is_mapping ? json_pointer_token(top.key) : std::to_string(top.index++));
    // A mapping's member is on its key's line (a block mapping value starts below it).
    lines.emplace(pointer, static_cast<int>((top.is_mapping ? top.key_line : line) + 1));
    if (top.is_mapping) {
      top.value[top.key] = std::move(value);
      top.has_key = false;
    } else {
      top.value.push_back(std::move(value));
    }
    return true;
  };
  auto child_pointer = [&]() {
    if (stack.empty()) return std::string();
    const Level& top = stack.back();
    return top.pointer + "/" + (top.is_mapping ? json_pointer_token(top.key) : std::to_string(top.index));
  };
  while (true) {
    yaml_event_t event;
    if (!yaml_parser_parse(&parser, &event)) {
      const std::size_t line = parser.problem_mark.line;
      fail(line, std::string("not valid YAML: ") + (parser.problem ? parser.problem : "syntax error"));
    }
    const std::unique_ptr<yaml_event_t, decltype(&yaml_event_delete)> event_guard(&event, &yaml_event_delete);
    const std::size_t line = event.start_mark.line;
    switch (event.type) {
      case YAML_STREAM_END_EVENT:
        if (!have_root) return ojson::object();
        return root;
      case YAML_DOCUMENT_START_EVENT:
        if (++documents > 1) fail(line, "more than one YAML document (a manifest is one document)");
        break;
      case YAML_ALIAS_EVENT:
        fail(line, "YAML aliases are not supported in manifests");
        break;
      case YAML_SCALAR_EVENT: {
        const std::string s(reinterpret_cast<const char*>(event.data.scalar.value), event.data.scalar.length);
        const bool plain = event.data.scalar.style == YAML_PLAIN_SCALAR_STYLE;
        const bool is_key = !stack.empty() && stack.back().is_mapping && !stack.back().has_key;
        place(is_key || !plain ? ojson(s) : plain_scalar(s, [&](const std::string& what) { fail(line, what); }), line,
              true);
        break;
      }
      case YAML_MAPPING_START_EVENT:
      case YAML_SEQUENCE_START_EVENT: {
        if (!stack.empty() && stack.back().is_mapping && !stack.back().has_key)
          fail(line, "a mapping key must be a plain string");
        if (static_cast<int>(stack.size()) >= kMaxJsonDepth)
          fail(line, "nesting deeper than " + std::to_string(kMaxJsonDepth) + " levels of mappings and sequences");
        Level l;
        l.is_mapping = event.type == YAML_MAPPING_START_EVENT;
        l.pointer = child_pointer();
        l.value = l.is_mapping ? ojson::object() : ojson::array();
        l.start_line = line;
        stack.push_back(std::move(l));
        break;
      }
      case YAML_MAPPING_END_EVENT:
      case YAML_SEQUENCE_END_EVENT: {
        // A container's line is where it starts.
        Level done = std::move(stack.back());
        stack.pop_back();
        place(std::move(done.value), done.start_line, false);
        break;
      }
      default:
        break;
    }
  }
}

}  // namespace tryon::batch::internal
