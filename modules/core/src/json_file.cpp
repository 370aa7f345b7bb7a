#include "tryon/core/json_file.h"

#include "tryon/core/atomic_file.h"
#include "tryon/core/errors.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <vector>

namespace tryon {

namespace {

// A SAX handler that builds the document as nlohmann's own DOM parser does,
// but refuses nesting deeper than kMaxJsonDepth and turns every parser error
// (syntax, and numbers that overflow a double, which nlohmann reports as
// out_of_range.406 without a position) into InvalidInput with the line.
template <class Json>
class BoundedDomBuilder {
 public:
  using number_integer_t = typename Json::number_integer_t;
  using number_unsigned_t = typename Json::number_unsigned_t;
  using number_float_t = typename Json::number_float_t;
  using string_t = typename Json::string_t;
  using binary_t = typename Json::binary_t;

  BoundedDomBuilder(std::string_view text, const std::string& name) : text_(text), name_(name) {}

  Json take() { return std::move(root_); }

  bool null() { return add(Json(nullptr)); }
  bool boolean(bool v) { return add(Json(v)); }
  bool number_integer(number_integer_t v) { return add(Json(v)); }
  bool number_unsigned(number_unsigned_t v) { return add(Json(v)); }
  bool number_float(number_float_t v, const string_t&) { return add(Json(v)); }
  bool string(string_t& v) { return add(Json(std::move(v))); }
  bool binary(binary_t& v) { return add(Json(std::move(v))); }
  bool start_object(std::size_t) { return open(Json::object()); }
  bool key(string_t& k) {
    key_ = std::move(k);
    return true;
  }
  bool end_object() { return close(); }
  bool start_array(std::size_t) { return open(Json::array()); }
  bool end_array() { return close(); }

  template <class Exception>
  bool parse_error(std::size_t byte, const std::string&, const Exception& e) {
    fail(byte, e.what());
    return false;
  }

 private:
  bool add(Json value) {
    if (stack_.empty()) {
      root_ = std::move(value);
      return true;
    }
    Json& top = *stack_.back();
    if (top.is_object()) {
      if (top.size() >= kMaxJsonObjectMembers)
        throw InvalidInput(name_ + ": not valid JSON: an object with more than " +
                           std::to_string(kMaxJsonObjectMembers) + " members");
      top[key_] = std::move(value);
    } else {
      top.push_back(std::move(value));
    }
    return true;
  }

  Json* last_added() {
    if (stack_.empty()) return &root_;
    Json& top = *stack_.back();
    return top.is_object() ? &top[key_] : &top.back();
  }

  bool open(Json container) {
    if (static_cast<int>(stack_.size()) >= kMaxJsonDepth)
      fail(nesting_byte(), "nesting deeper than " + std::to_string(kMaxJsonDepth) + " levels of arrays and objects");
    add(std::move(container));
    stack_.push_back(last_added());
    return true;
  }

  bool close() {
    stack_.pop_back();
    return true;
  }

  // The SAX interface gives no position for a container's start: the deep
  // bracket is found by scanning the text (outside strings) for the first
  // point where the nesting passes the limit.
  std::size_t nesting_byte() const {
    int depth = 0;
    bool in_string = false, escaped = false;
    for (std::size_t i = 0; i < text_.size(); ++i) {
      const char c = text_[i];
      if (in_string) {
        if (escaped) escaped = false;
        else if (c == '\\') escaped = true;
        else if (c == '"') in_string = false;
      } else if (c == '"') {
        in_string = true;
      } else if (c == '[' || c == '{') {
        if (++depth > kMaxJsonDepth) return i + 1;
      } else if (c == ']' || c == '}') {
        --depth;
      }
    }
    return text_.size();
  }

  [[noreturn]] void fail(std::size_t byte, const std::string& what) const {
    // byte is 1-based (size + 1 at the end of the input): the line is one
    // more than the newlines before that byte.
    const std::size_t b = std::min<std::size_t>(byte, text_.size() + 1);
    const auto end = text_.begin() + static_cast<std::ptrdiff_t>(b > 0 ? b - 1 : 0);
    const long line = 1 + std::count(text_.begin(), end, '\n');
    throw InvalidInput(name_ + ":" + std::to_string(line) + ": not valid JSON: " + what);
  }

  std::string_view text_;
  const std::string& name_;
  Json root_;
  std::vector<Json*> stack_;
  string_t key_;
};

template <class Json>
Json parse_bounded(std::string_view text, const std::string& name) {
  BoundedDomBuilder<Json> builder(text, name);
  Json::sax_parse(text.begin(), text.end(), &builder);
  return builder.take();
}

}  // namespace

nlohmann::json parse_json_text(std::string_view text, const std::string& name) {
  return parse_bounded<nlohmann::json>(text, name);
}

nlohmann::ordered_json parse_ordered_json_text(std::string_view text, const std::string& name) {
  return parse_bounded<nlohmann::ordered_json>(text, name);
}

nlohmann::json read_json_file(const std::filesystem::path& path) {
  return parse_json_text(read_file_to_string(path), path.string());
}

long long json_integer(const nlohmann::json& value, const std::string& what, long long lo, long long hi) {
  const auto refuse = [&] {
    throw InvalidInput(what + " must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  };
  if (value.is_number_unsigned()) {
    if (value.get<std::uint64_t>() > static_cast<std::uint64_t>(std::max(hi, 0LL))) refuse();
  } else if (!value.is_number_integer()) {
    refuse();
  }
  const long long v = value.get<long long>();
  if (v < lo || v > hi) refuse();
  return v;
}

std::string json_pointer_token(const std::string& key) {
  std::string out;
  for (const char c : key) {
    if (c == '~')
      out += "~0";
    else if (c == '/')
      out += "~1";
    else
      out += c;
  }
  return out;
}

std::map<std::string, int> json_value_lines(std::string_view text) {
  std::map<std::string, int> lines;
  struct Level {
    bool is_object;
    std::string prefix;
    int index = 0;
    std::string key;
  };
  std::vector<Level> stack;
  int line = 1;
  // A UTF-8 byte order mark, which the parser skips too.
  std::size_t i = text.substr(0, 3) == "\xEF\xBB\xBF" ? 3 : 0;
  auto skip_space = [&] {
    while (i < text.size() && std::isspace(static_cast<unsigned char>(text[i]))) {
      if (text[i] == '\n') ++line;
      ++i;
    }
  };
  // A string literal from its opening quote, decoded by nlohmann (escapes
  // included: a key "caf\u00e9" is the pointer token "café").
  auto read_string = [&] {
    const std::size_t start = i++;
    while (i < text.size() && text[i] != '"') i += text[i] == '\\' ? 2 : 1;
    ++i;
    return nlohmann::json::parse(text.substr(start, i - start)).get<std::string>();
  };
  auto read_key = [&](Level& l) {
    skip_space();
    l.key = read_string();
    skip_space();
    ++i;  // ':'
  };
  auto current_pointer = [&]() -> std::string {
    if (stack.empty()) return "";
    const Level& l = stack.back();
    return l.prefix + "/" + (l.is_object ? json_pointer_token(l.key) : std::to_string(l.index));
  };
  bool expect_value = true;
  while (true) {
    skip_space();
    if (i >= text.size()) break;
    const char c = text[i];
    if (expect_value) {
      lines.emplace(current_pointer(), line);
      if (c == '{' || c == '[') {
        stack.push_back({c == '{', current_pointer(), 0, ""});
        ++i;
        skip_space();
        if (i < text.size() && (text[i] == '}' || text[i] == ']')) {
          ++i;
          stack.pop_back();
          expect_value = false;
          continue;
        }
        if (stack.back().is_object) read_key(stack.back());
        continue;
      }
      if (c == '"')
        read_string();
      else
        while (i < text.size() && !std::isspace(static_cast<unsigned char>(text[i])) && text[i] != ',' &&
               text[i] != '}' && text[i] != ']')
          ++i;
      expect_value = false;
      continue;
    }
    if (stack.empty()) break;
    if (c == ',') {
      ++i;
      Level& l = stack.back();
      if (l.is_object)
        read_key(l);
      else
        ++l.index;
      expect_value = true;
    } else {  // '}' or ']' in valid JSON
      ++i;
      stack.pop_back();
    }
  }
  return lines;
}

int json_line_of(const std::map<std::string, int>& lines, const std::string& pointer) {
  std::string p = pointer;
  while (true) {
    if (const auto it = lines.find(p); it != lines.end()) return it->second;
    const auto slash = p.rfind('/');
    if (slash == std::string::npos) return 0;
    p.resize(slash);
  }
}

void check_text_size(std::string_view text, std::size_t limit, const std::string& name, const std::string& what) {
  if (text.size() > limit)
    throw InvalidInput(name + ": " + what + " of " + std::to_string(text.size()) + " bytes is larger than the limit of " +
                       std::to_string(limit) + " bytes");
}

}  // namespace tryon
