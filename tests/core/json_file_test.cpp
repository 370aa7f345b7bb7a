#include "support/test_support.h"

#include "tryon/core/atomic_file.h"
#include "tryon/core/errors.h"
#include "tryon/core/json_file.h"

#include <nlohmann/json.hpp>

using namespace tryon;

TEST_CASE("JSON errors name the file and the line where parsing stopped", "[core][json_file]") {
  CHECK(parse_json_text(R"({"a": [1, 2]})", "x.json").at("a").size() == 2);
  CHECK_THROWS_WITH(parse_json_text("{\n  \"a\": 1,\n  \"b\": ]\n}", "x.json"), Catch::StartsWith("x.json:3: not valid JSON"));
  CHECK_THROWS_WITH(parse_json_text("", "empty.json"), Catch::StartsWith("empty.json:1: not valid JSON"));
  test::ScratchDir dir;
  write_file_atomically(dir / "f.json", std::string("[1,\n2,\n"));
  CHECK_THROWS_AS(read_json_file(dir / "f.json"), InvalidInput);
  CHECK_THROWS_WITH(read_json_file(dir / "f.json"), Catch::Contains("f.json:3: not valid JSON"));
  CHECK_THROWS_AS(read_json_file(dir / "missing.json"), IoError);
}

TEST_CASE("JSON numbers beyond a double, deep nesting: InvalidInput with the line", "[core][json_file]") {
  // nlohmann reports 1e400 as out_of_range.406, without a position.
  CHECK_THROWS_WITH(parse_json_text("{\n  \"a\": 1,\n  \"b\": 1e400\n}", "big.json"),
                    Catch::StartsWith("big.json:3: not valid JSON") && Catch::Contains("1e400"));
  CHECK_THROWS_AS(parse_ordered_json_text("[-1e400]", "neg.json"), InvalidInput);
  CHECK(parse_json_text("[1e308, -1e-400]", "ok.json").at(0).get<double>() == 1e308);
  // Nesting: the limit is accepted, one more level is refused at its line.
  const std::string at_limit = std::string(kMaxJsonDepth, '[') + std::string(kMaxJsonDepth, ']');
  CHECK(parse_json_text(at_limit, "deep.json").is_array());
  const std::string deeper = "{\"a\":\n" + std::string(kMaxJsonDepth, '[') + std::string(kMaxJsonDepth, ']') + "}";
  CHECK_THROWS_WITH(parse_json_text(deeper, "deeper.json"),
                    Catch::StartsWith("deeper.json:2: not valid JSON: nesting deeper than 64"));
  // A hostile depth costs no more than the limit.
  const std::string hostile(200000, '[');
  CHECK_THROWS_WITH(parse_ordered_json_text(hostile, "h.json"), Catch::Contains("nesting deeper than"));
  // Brackets inside strings do not count.
  const std::string quoted = "[\"" + std::string(100, '[') + "\"]";
  CHECK(parse_json_text(quoted, "q.json").at(0).get<std::string>().size() == 100);
  // Objects are bounded in their members (ordered ones search them linearly).
  std::string wide = "{";
  for (std::size_t k = 0; k <= kMaxJsonObjectMembers; ++k) wide += (k ? ",\"" : "\"") + std::to_string(k) + "\":0";
  wide += "}";
  CHECK_THROWS_WITH(parse_ordered_json_text(wide, "wide.json"), Catch::Contains("more than 100000 members"));
  // The ordered variant keeps member order and the same error lines.
  CHECK(parse_ordered_json_text(R"({"z": 1, "a": 2})", "o.json").begin().key() == "z");
  CHECK_THROWS_WITH(check_text_size(std::string(11, 'x'), 10, "m.json", "a manifest"),
                    Catch::Contains("m.json: a manifest of 11 bytes is larger than the limit of 10 bytes"));
}

TEST_CASE("json_value_lines: the line of every value by JSON pointer, escaped keys and strings included",
          "[core][json_file]") {
  const std::string text =
      "{\n"
      "  \"a\": 1,\n"
      "  \"b/c~\": {\"x\": [10,\n"
      "    20, {}, []],\n"
      "    \"caf\\u00e9\": \"} ] , \\\" {\"\n"
      "  },\n"
      "  \"list\": [\n"
      "    {\"k\": null}\n"
      "  ]\n"
      "}\n";
  REQUIRE_NOTHROW(tryon::parse_json_text(text, "t.json"));
  const std::map<std::string, int> lines = tryon::json_value_lines(text);
  const std::map<std::string, int> expected = {
      {"", 1},          {"/a", 2},        {"/b~1c~0", 3}, {"/b~1c~0/x", 3},  {"/b~1c~0/x/0", 3},
      {"/b~1c~0/x/1", 4}, {"/b~1c~0/x/2", 4}, {"/b~1c~0/x/3", 4}, {"/b~1c~0/caf\xc3\xa9", 5},
      {"/list", 7},     {"/list/0", 8},   {"/list/0/k", 8}};
  CHECK(lines == expected);
  // A pointer with no value of its own is placed at its closest enclosing value.
  CHECK(tryon::json_line_of(lines, "/list/0/unknown") == 8);
  CHECK(tryon::json_line_of(lines, "/b~1c~0/x/7") == 3);
  CHECK(tryon::json_line_of(lines, "/nothing") == 1);
  CHECK(tryon::json_line_of({}, "/a") == 0);
  CHECK(tryon::json_pointer_token("a/b~c") == "a~1b~0c");
  // After a byte order mark (which the parser accepts) the lines are the same.
  const std::string with_bom = "\xEF\xBB\xBF" + text;
  REQUIRE_NOTHROW(tryon::parse_json_text(with_bom, "t.json"));
  CHECK(tryon::json_value_lines(with_bom) == expected);
}

TEST_CASE("json_integer: integers in range only (found by fuzz_measure_definition)", "[core][json_file]") {
  using nlohmann::json;
  CHECK(json_integer(json(42), "n", 0, 100) == 42);
  CHECK(json_integer(json(-3), "n", -5, 5) == -3);
  CHECK_THROWS_WITH(json_integer(json(1.33856e128), "num_vertices", 4, 1 << 30),
                    Catch::Contains("num_vertices must be an integer in [4, 1073741824]"));
  CHECK_THROWS_AS(json_integer(json(2.5), "n", 0, 10), InvalidInput);
  CHECK_THROWS_AS(json_integer(json("7"), "n", 0, 10), InvalidInput);
  CHECK_THROWS_AS(json_integer(json(11), "n", 0, 10), InvalidInput);
  CHECK_THROWS_AS(json_integer(json(18446744073709551615ULL), "n", 0, 10), InvalidInput);
}

