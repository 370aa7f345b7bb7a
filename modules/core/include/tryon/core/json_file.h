#pragma once
// JSON text and files parsed with an error that names the file and the line
// (nlohmann-json reports a byte offset). Every failure is an InvalidInput:
// syntax errors, numbers outside the range of a double (1e400), nesting
// deeper than kMaxJsonDepth, objects of more than kMaxJsonObjectMembers
// members and text longer than the caller's limit.
#include <nlohmann/json_fwd.hpp>

#include <cstddef>
#include <filesystem>
#include <map>
#include <string>
#include <string_view>

namespace tryon {

/// Deepest nesting of arrays and objects accepted. Our files nest at most
/// five levels; the limit keeps a hostile `[[[[...` from costing time and
/// memory that grow with its depth.
inline constexpr int kMaxJsonDepth = 64;

/// Most members of one object accepted. Members of an object that keeps
/// their order are found by a linear search, so a hostile object of a
/// million keys would cost a million squared comparisons.
inline constexpr std::size_t kMaxJsonObjectMembers = 100000;

/// `text` parsed; InvalidInput "<name>:<line>: not valid JSON: <what is wrong>".
nlohmann::json parse_json_text(std::string_view text, const std::string& name);
/// The same, keeping the order of object members.
nlohmann::ordered_json parse_ordered_json_text(std::string_view text, const std::string& name);

/// The file read (IoError if unreadable) and parsed as by parse_json_text.
nlohmann::json read_json_file(const std::filesystem::path& path);

/// The integer `value` holds, in [lo, hi]: InvalidInput "<what> must be an
/// integer in [lo, hi]" for another type, a fraction, or a value out of the
/// range (nlohmann's get<int>() of 1e128 is an undefined conversion).
long long json_integer(const nlohmann::json& value, const std::string& what, long long lo, long long hi);

/// The 1-based line where each value of `text` starts, by JSON pointer (""
/// for the root, "/motion/fps", "/garments/0"), for messages that name the
/// line of a value that parsed but is wrong. nlohmann-json keeps no
/// positions, so the text is scanned again. @pre text is valid JSON (parse
/// it first: parse_json_text).
std::map<std::string, int> json_value_lines(std::string_view text);
/// The line of the value at `pointer`, else of its closest enclosing value
/// in `lines` (an unknown key's object); 0 when none is there.
int json_line_of(const std::map<std::string, int>& lines, const std::string& pointer);
/// A key as a JSON pointer token (RFC 6901: "~" as "~0", "/" as "~1").
std::string json_pointer_token(const std::string& key);

/// Throws InvalidInput "<name>: <what> of <size> bytes is larger than the
/// limit of <limit> bytes" when text is longer than `limit`.
void check_text_size(std::string_view text, std::size_t limit, const std::string& name, const std::string& what);

}  // namespace tryon
