#pragma once
// What the text readers (OBJ, OFF, STL) share: lines with their numbers,
// whitespace tokens, and numbers parsed exactly (std::from_chars) with the
// token quoted in messages.
#include <charconv>
#include <string>
#include <string_view>

namespace tryon::io::internal {

inline bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

inline std::string_view trim(std::string_view s) {
  while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_space(s.back())) s.remove_suffix(1);
  return s;
}

/// Splits off the next whitespace-separated token of `s` (advancing `s`).
inline std::string_view next_token(std::string_view& s) {
  std::size_t i = 0;
  while (i < s.size() && is_space(s[i])) ++i;
  std::size_t j = i;
  while (j < s.size() && !is_space(s[j])) ++j;
  const std::string_view token = s.substr(i, j - i);
  s.remove_prefix(j);
  return token;
}

/// A token for a message: at most 40 characters, control and non-ASCII bytes as '?'.
inline std::string quoted(std::string_view token) {
  std::string t(token.substr(0, 40));
  for (char& c : t)
    if (static_cast<unsigned char>(c) < 32 || static_cast<unsigned char>(c) > 126) c = '?';
  return "'" + t + (token.size() > 40 ? "...'" : "'");
}

/// The whole token as a double (a leading '+' allowed); false if it is not
/// one. Out-of-range values (1e400) are not numbers here.
inline bool parse_number(std::string_view token, double& value) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
  return !token.empty() && ec == std::errc() && end == token.data() + token.size();
}

/// The whole token as a 64-bit integer; false if it is not one (or overflows).
inline bool parse_integer(std::string_view token, long long& value) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
  return !token.empty() && ec == std::errc() && end == token.data() + token.size();
}

/// Lines of a text one at a time, without their '\n', with 1-based numbers.
class LineCursor {
 public:
  explicit LineCursor(std::string_view text) : text_(text) {}

  /// The next line; false at the end of the text.
  bool next(std::string_view& line) {
    if (pos_ >= text_.size()) return false;
    std::size_t eol = text_.find('\n', pos_);
    if (eol == std::string_view::npos) eol = text_.size();
    line = text_.substr(pos_, eol - pos_);
    pos_ = eol + 1;
    ++number_;
    return true;
  }
  /// The next line that holds a token once `comment` and what follows it are
  /// cut off ('\0': no comments); false at the end.
  bool next_content(std::string_view& line, char comment) {
    while (next(line)) {
      if (comment != '\0') {
        const std::size_t c = line.find(comment);
        if (c != std::string_view::npos) line = line.substr(0, c);
      }
      if (!trim(line).empty()) return true;
    }
    return false;
  }
  int number() const { return number_; }

 private:
  std::string_view text_;
  std::size_t pos_ = 0;
  int number_ = 0;
};

}  // namespace tryon::io::internal
