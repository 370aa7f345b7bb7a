#include "motion/motion_test_support.h"

#include "tryon/core/atomic_file.h"
#include "tryon/core/errors.h"
#include "tryon/motion/bvh.h"
#include "tryon/motion/kinematics.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <random>
#include <sstream>

using namespace tryon;
using namespace tryon::motion;

namespace {

// The numbers of one data line, read independently of the parser (istringstream).
std::vector<double> numbers_of_line(const std::string& text, int line_number) {
  std::istringstream in(text);
  std::string line;
  for (int i = 0; i < line_number && std::getline(in, line); ++i) {
  }
  std::istringstream ls(line);
  std::vector<double> v;
  double x;
  while (ls >> x) v.push_back(x);
  return v;
}

int line_of(const std::string& text, const std::string& needle) {
  const std::size_t at = text.find(needle);
  REQUIRE(at != std::string::npos);
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + at, '\n'));
}

void require_same(const BvhMotion& a, const BvhMotion& b) {
  REQUIRE(a.joints.size() == b.joints.size());
  for (std::size_t j = 0; j < a.joints.size(); ++j) {
    INFO("joint " << a.joints[j].name);
    REQUIRE(a.joints[j].name == b.joints[j].name);
    REQUIRE(a.joints[j].parent == b.joints[j].parent);
    REQUIRE(a.joints[j].offset == b.joints[j].offset);
    REQUIRE(a.joints[j].channels == b.joints[j].channels);
    REQUIRE(a.joints[j].first_channel == b.joints[j].first_channel);
    REQUIRE(a.joints[j].has_end_site == b.joints[j].has_end_site);
    if (a.joints[j].has_end_site) REQUIRE(a.joints[j].end_site == b.joints[j].end_site);
  }
  REQUIRE(a.num_channels == b.num_channels);
  REQUIRE(a.num_frames == b.num_frames);
  REQUIRE(a.frame_time == b.frame_time);
}

}  // namespace

TEST_CASE("BVH: the five data files load with the right joint, channel and frame counts", "[motion][bvh][data]") {
  const auto fixtures = test::bvh_fixtures();
  for (const auto& fx : fixtures) {
    INFO(fx.label);
    BvhReadInfo info;
    const BvhMotion m = read_bvh(fx.path, {}, &info);
    REQUIRE(static_cast<int>(m.joints.size()) == fx.joints);
    REQUIRE(m.num_frames == fx.frames);
    REQUIRE(m.num_channels == fx.channels);
    REQUIRE(m.values.size() == static_cast<std::size_t>(fx.frames) * fx.channels);
    REQUIRE(m.frame_time == Approx(fx.frame_time).epsilon(1e-12));
    REQUIRE(m.joints[0].name == "Hips");
    REQUIRE(m.joints[0].channels.size() == 6);
    REQUIRE(info.extra_frames_ignored == fx.data_frames - fx.frames);
    REQUIRE(info.warnings.size() == (fx.data_frames > fx.frames ? 1u : 0u));
    // First and last kept frame, against an independent reading of the text.
    const std::string text = read_file_to_string(fx.path);
    const int first_data_line = line_of(text, "Frame Time") + 1;
    for (int f : {0, fx.frames - 1}) {
      const std::vector<double> expected = numbers_of_line(text, first_data_line + f);
      REQUIRE(static_cast<int>(expected.size()) == fx.channels);
      for (int c = 0; c < fx.channels; ++c) REQUIRE(m.value(f, c) == expected[c]);
    }
    // The strict reader refuses a file with more frames of data than announced.
    BvhReadOptions strict;
    strict.strict_frame_count = true;
    if (fx.data_frames > fx.frames)
      REQUIRE_THROWS_WITH(read_bvh(fx.path, strict), Catch::Contains("more frames than 'Frames: 3069'"));
    else
      REQUIRE(read_bvh(fx.path, strict).num_frames == fx.frames);
  }
  if (!fixtures.empty()) {
    // Boxing_Toes lists Z X Y rotations; the CMU files Z Y X (and Z X Y on some arms).
    const BvhMotion boxing = read_bvh(fixtures.back().path);
    if (fixtures.back().label == "Boxing_Toes") {
      REQUIRE(boxing.find_joint("Ab") == 1);
      REQUIRE(boxing.joints[1].channels ==
              std::vector<Channel>{Channel::Zrotation, Channel::Xrotation, Channel::Yrotation});
      REQUIRE(boxing.joints[boxing.find_joint("Head")].has_end_site);
    }
  }
}

TEST_CASE("BVH: tabs, CRLF, channel subsets and orders, position channels on joints, names with spaces",
          "[motion][bvh]") {
  const std::string text =
      "HIERARCHY\r\n"
      "ROOT Bip01 Pelvis {\r\n"
      "\tOFFSET 1 2 3\r\n"
      "\tCHANNELS 3 Yposition Xrotation Zposition\r\n"
      "\tJOINT L_Thigh\r\n"
      "\t{\r\n"
      "\t\tOFFSET\t0.5 -1 +0\r\n"
      "\t\tCHANNELS 6 Zrotation Xposition Yrotation Yposition Xrotation Zposition\r\n"
      "\t\tEnd Site\r\n"
      "\t\t{\r\n"
      "\t\t\tOFFSET 0 -4 .5\r\n"
      "\t\t}\r\n"
      "\t}\r\n"
      "\tJOINT fixed\r\n"
      "\t{\r\n"
      "\t\tOFFSET 0 1 0\r\n"
      "\t\tCHANNELS 0\r\n"
      "\t\tend site\r\n"
      "\t\t{ OFFSET 0 1 0 }\r\n"
      "\t}\r\n"
      "}\r\n"
      "motion\r\n"
      "Frames:\t2\r\n"
      "Frame Time:  0.5\r\n"
      "1 2 3 4 5 6 7 8 9\r\n"
      "\t-1e-3   -.5 +7 0 0 0 0 0 0 \r\n"
      "\r\n\r\n   \r\n";
  const BvhMotion m = parse_bvh(text, "t.bvh");
  REQUIRE(m.joints.size() == 3);
  REQUIRE(m.joints[0].name == "Bip01 Pelvis");
  REQUIRE(m.joints[1].name == "L_Thigh");
  REQUIRE(m.joints[1].parent == 0);
  REQUIRE(m.joints[2].parent == 0);
  REQUIRE(m.joints[0].offset == Eigen::Vector3d(1, 2, 3));
  REQUIRE(m.joints[0].channels == std::vector<Channel>{Channel::Yposition, Channel::Xrotation, Channel::Zposition});
  REQUIRE(m.joints[1].channels.size() == 6);
  REQUIRE(m.joints[1].channels[1] == Channel::Xposition);
  REQUIRE(m.joints[1].first_channel == 3);
  REQUIRE(m.joints[2].channels.empty());
  REQUIRE(m.joints[2].first_channel == 9);
  REQUIRE(m.joints[1].has_end_site);
  REQUIRE(m.joints[1].end_site == Eigen::Vector3d(0, -4, 0.5));
  REQUIRE(m.joints[2].has_end_site);
  REQUIRE(m.num_channels == 9);
  REQUIRE(m.num_frames == 2);
  REQUIRE(m.frame_time == 0.5);
  REQUIRE(m.value(0, 8) == 9);
  REQUIRE(m.value(1, 0) == -1e-3);
  REQUIRE(m.value(1, 1) == -0.5);
  REQUIRE(m.value(1, 2) == 7);
  REQUIRE(m.frames_per_second() == 2.0);
  REQUIRE(m.duration_seconds() == 1.0);

  // A joint without a CHANNELS line has none, numbered where it stands (found by the fuzzer).
  const BvhMotion n = parse_bvh(
      "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\nJOINT b\n{\nOFFSET 1 0 0\n"
      "JOINT c\n{\nOFFSET 1 0 0\nCHANNELS 2 Yrotation Zrotation\n}\n}\n}\nMOTION\nFrames: 1\nFrame Time: 1\n1 2 3\n",
      "n.bvh");
  REQUIRE(n.joints[1].channels.empty());
  REQUIRE(n.joints[1].first_channel == 1);
  REQUIRE(n.joints[2].first_channel == 1);
  REQUIRE_NOTHROW(check_bvh(n));
  REQUIRE(parse_bvh(bvh_to_string(n), "n2.bvh").values == n.values);
}

TEST_CASE("BVH: read, write, read gives the same hierarchy and values", "[motion][bvh][data]") {
  std::vector<std::pair<std::string, std::string>> texts = {
      {"stick", test::stick_figure_bvh({std::vector<double>(54, 0.1), std::vector<double>(54, -1e-7)})}};
  for (const auto& fx : test::bvh_fixtures()) texts.emplace_back(fx.label, read_file_to_string(fx.path));
  for (const auto& [label, text] : texts) {
    INFO(label);
    const BvhMotion a = parse_bvh(text, label);
    // Exact: shortest round-trip decimals.
    const std::string written = bvh_to_string(a);
    const BvhMotion b = parse_bvh(written, label + " (written)");
    require_same(a, b);
    REQUIRE(a.values == b.values);
    REQUIRE(bvh_to_string(b) == written);  // writing is a fixed point
    // To the printed precision.
    BvhWriteOptions four;
    four.decimals = 4;
    const BvhMotion c = parse_bvh(bvh_to_string(a, four), label + " (4 decimals)");
    REQUIRE(c.joints.size() == a.joints.size());
    REQUIRE(c.num_frames == a.num_frames);
    double worst = 0;
    for (std::size_t i = 0; i < a.values.size(); ++i) worst = std::max(worst, std::abs(a.values[i] - c.values[i]));
    REQUIRE(worst <= 0.5e-4 * (1 + 1e-9));
    for (std::size_t j = 0; j < a.joints.size(); ++j)
      REQUIRE((a.joints[j].offset - c.joints[j].offset).cwiseAbs().maxCoeff() <= 0.5e-4 * (1 + 1e-9));
  }
}

TEST_CASE("BVH: malformed input names the line and what was expected", "[motion][bvh]") {
  const std::string head = "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
                           "  JOINT LeftArm\n  {\n    OFFSET 1 0 0\n    CHANNELS 3 Zrotation Xrotation Yrotation\n"
                           "    End Site\n    {\n      OFFSET 1 0 0\n    }\n  }\n}\n";
  const std::string motion = "MOTION\nFrames: 2\nFrame Time: 0.01\n";
  const std::string row = "0 1 2 3 4 5 6 7 8\n";
  struct Case {
    std::string text;
    std::string expected;
  };
  const std::vector<Case> cases = {
      {"", "bad.bvh: file is empty"},
      {"   \n\n", "bad.bvh:1: expected 'HIERARCHY' at the start of a BVH file, found end of file"},
      {"HIERARCHY\nJOINT x\n", "bad.bvh:2: expected 'ROOT' after HIERARCHY, found 'JOINT'"},
      {"HIERARCHY\nROOT\n{\n", "bad.bvh:2: expected a joint name after ROOT"},
      {"HIERARCHY\nROOT Hips\n  OFFSET 0 0 0\n", "bad.bvh:3: expected '{' after ROOT Hips, found 'OFFSET'"},
      {"HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n JOINT LeftArm\n OFFSET 1 0 0\n",
       "bad.bvh:6: expected '{' after JOINT LeftArm, found 'OFFSET'"},
      {"HIERARCHY\nROOT Hips\n{\n OFFSET 0 0\n CHANNELS 0\n}\n",
       "bad.bvh:5: expected a finite number (z of the OFFSET of ROOT Hips), found 'CHANNELS'"},
      {"HIERARCHY\nROOT Hips\n{\n OFFSET 0 nan 0\n}\n", "bad.bvh:4: expected a finite number (y of the OFFSET"},
      {"HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 3 Xrotation Wrotation Zrotation\n}\n",
       "bad.bvh:5: unknown channel 'Wrotation' in ROOT Hips (expected Xposition"},
      {"HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 3 Xrotation Zrotation Xrotation\n}\n",
       "bad.bvh:5: channel Xrotation appears twice"},
      {"HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 6 Xrotation Yrotation Zrotation\n JOINT A\n",
       "bad.bvh:6: CHANNELS 6 in ROOT Hips lists 3 channels, then 'JOINT': expected 6"},
      {"HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 7 Xrotation\n}\n",
       "bad.bvh:5: expected the number of channels (0 to 6) after CHANNELS in ROOT Hips, found '7'"},
      {"HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 0\n Xrotation\n}\n",
       "bad.bvh:6: expected 'OFFSET', 'CHANNELS', 'JOINT', 'End Site' or '}' in ROOT Hips, found 'Xrotation'"},
      {"HIERARCHY\nROOT Hips\n{\n CHANNELS 0\n}\n", "bad.bvh:5: ROOT Hips has no OFFSET"},
      {"HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n JOINT A\n {\n OFFSET 1 0 0\n}\nMOTION\n",
       "bad.bvh:9: unexpected 'MOTION' inside ROOT Hips (opened on line 2): missing '}'"},
      {"HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n JOINT A\n {\n OFFSET 1 0 0\n }\n",
       "bad.bvh:8: unexpected end of file inside ROOT Hips (opened on line 2): missing '}'"},
      {"HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n End Site\n {\n OFFSET 1 0 0\n JOINT B\n",
       "bad.bvh:8: expected 'OFFSET' or '}' in the End Site of ROOT Hips, found 'JOINT'"},
      {"HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n End Sight\n", "bad.bvh:5: expected 'Site' after 'End'"},
      {"HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n JOINT A\n {\n OFFSET 1 0 0\n }\n JOINT A\n {\n",
       "bad.bvh:9: second joint named 'A' (the first is on line 5)"},
      {"HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n}\n}\nMOTION\n",
       "bad.bvh:6: expected 'MOTION' after the hierarchy (ROOT Hips ended on line 5), found '}'"},
      {head + "ROOT Other\n{\n", "bad.bvh:16: second ROOT 'Other': a BVH file must have exactly one skeleton"},
      {head + "MOTION\nFrame Time: 0.1\n", "bad.bvh:17: expected 'Frames: N', found 'Frame Time: 0.1'"},
      {head + "MOTION\nFrames: -3\n", "bad.bvh:17: expected a whole number of frames >= 0 after 'Frames:', found '-3'"},
      {head + "MOTION\nFrames: 2\n0 1 2\n", "bad.bvh:18: expected 'Frame Time: seconds', found '0 1 2'"},
      {head + "MOTION\nFrames: 2\nFrame Time: 0\n", "bad.bvh:18: the frame time must be > 0 seconds, found '0'"},
      {head + "MOTION\nFrames: 2\nFrame Time: -0.01\n", "bad.bvh:18: the frame time must be > 0 seconds"},
      {head + "MOTION\nFrames: 2\nFrame Time: abc\n", "bad.bvh:18: expected a number of seconds after 'Frame Time:'"},
      {head + motion + row + "0 1 2 3 4 5 6 7\n", "bad.bvh:20: frame 2 has 8 values, expected 9 (one per channel)"},
      {head + motion + row + "0 1 2 3 4 5 6 7 8 9\n", "bad.bvh:20: frame 2 has 10 values, expected 9"},
      {head + motion + row, "bad.bvh:17: 'Frames: 2' but the file has 1 frame of data"},
      {"HIERARCHY\nROOT a\n{\nOFFSET 0 0 4\n}\nMOTION\nFrames: 0001255025303\nFrame Time: 1\n",
       "bad.bvh:7: the hierarchy has no channels, so there is no motion for 'Frames: 1255025303'"},
      {head + motion + row + "0 1 2 3 x 5 6 7 8\n", "bad.bvh:20: frame 2, value 5: 'x' is not a finite number"},
      {head + motion + row + "0 1 2 3 1e999 5 6 7 8\n", "bad.bvh:20: frame 2, value 5: '1e999' is not a finite"},
      {head + motion + row + "0 1 2 3 inf 5 6 7 8\n", "bad.bvh:20: frame 2, value 5: 'inf'"},
      {head + motion + row + "0 1 2 3 4,5 6 7 8 9\n", "bad.bvh:20: frame 2, value 5: '4,5'"},
      {head + motion + row + "0 1 2 3 4 5 6 7 8\n" + std::string("1 2\0 3", 6), "bad.bvh:21: binary data (NUL byte)"},
  };
  for (const Case& c : cases) {
    INFO("input:\n" << c.text);
    REQUIRE_THROWS_AS(parse_bvh(c.text, "bad.bvh"), InvalidInput);
    REQUIRE_THROWS_WITH(parse_bvh(c.text, "bad.bvh"), Catch::Contains(c.expected));
  }
  // A valid file from the same pieces, so the cases above fail for the reason named.
  REQUIRE(parse_bvh(head + motion + row + row, "good.bvh").num_frames == 2);
  // An extra complete frame: kept out with a warning, or an error when strict.
  BvhReadInfo info;
  REQUIRE(parse_bvh(head + motion + row + row + row, "x.bvh", {}, &info).num_frames == 2);
  REQUIRE(info.extra_frames_ignored == 1);
  REQUIRE_THAT(info.warnings.at(0), Catch::Contains("x.bvh:21: 1 frame of data after the 2 announced"));
  BvhReadOptions strict;
  strict.strict_frame_count = true;
  REQUIRE_THROWS_WITH(parse_bvh(head + motion + row + row + row, "x.bvh", strict),
                      Catch::Contains("x.bvh:21: more frames than 'Frames: 2' (line 17) announced"));
  // An extra incomplete frame is an error either way.
  REQUIRE_THROWS_WITH(parse_bvh(head + motion + row + row + "1 2\n", "x.bvh"),
                      Catch::Contains("x.bvh:21: frame 3 has 2 values, expected 9"));
}

TEST_CASE("BVH: truncating the real files anywhere gives an InvalidInput, never a crash", "[motion][bvh][data]") {
  std::mt19937 rng(20240605);
  for (const auto& fx : test::bvh_fixtures()) {
    INFO(fx.label);
    const std::string text = read_file_to_string(fx.path);
    // From the start of the last number of the last announced frame on, a cut can
    // leave a valid file (a shorter last number, or Boxing_Toes without its extra frame).
    std::size_t line_start = text.find('\n', text.find("Frame Time")) + 1;
    for (int f = 0; f + 1 < fx.frames; ++f) line_start = text.find('\n', line_start) + 1;
    std::size_t last = text.find('\n', line_start);
    if (last == std::string::npos) last = text.size();
    last = text.find_last_not_of(" \t\r\n", last);
    while (last > line_start && text[last - 1] != ' ' && text[last - 1] != '\t') --last;
    std::uniform_int_distribution<std::size_t> any(0, last - 1);
    std::vector<std::size_t> cuts = {0, 1, 9, 10, text.find("MOTION"), text.find("MOTION") + 6,
                                     text.find("Frame Time"), last - 1};
    // 60 cuts anywhere, 60 in the first 2000 bytes (the hierarchy), with a fixed seed.
    for (int i = 0; i < 60; ++i) cuts.push_back(any(rng));
    std::uniform_int_distribution<std::size_t> early(0, std::min<std::size_t>(2000, last - 1));
    for (int i = 0; i < 60; ++i) cuts.push_back(early(rng));
    for (std::size_t cut : cuts) {
      INFO("cut at byte " << cut);
      REQUIRE_THROWS_AS(parse_bvh(std::string_view(text).substr(0, cut), "cut.bvh"), InvalidInput);
    }
  }
}

TEST_CASE("BVH: shuffled tokens and flipped bytes give an InvalidInput or a valid motion, never a crash",
          "[motion][bvh][data]") {
  std::mt19937 rng(7);
  std::vector<std::string> texts = {test::stick_figure_bvh()};
  for (const auto& fx : test::bvh_fixtures()) {
    // The hierarchy and the first 20 frames keep each parse cheap.
    const std::string text = read_file_to_string(fx.path);
    std::size_t end = text.find("Frame Time");
    for (int i = 0; i < 21 && end != std::string::npos; ++i) end = text.find('\n', end + 1);
    std::string head = text.substr(0, end == std::string::npos ? text.size() : end + 1);
    const std::size_t frames_at = head.find("Frames:");
    head = head.substr(0, frames_at) + "Frames: 20" + head.substr(head.find('\n', frames_at));
    REQUIRE(parse_bvh(head, fx.label).num_frames == 20);
    texts.push_back(head);
  }
  int errors = 0, parsed = 0;
  for (const std::string& text : texts) {
    // Tokens with the whitespace after each.
    std::vector<std::string> tokens;
    for (std::size_t i = 0; i < text.size();) {
      std::size_t j = i;
      while (j < text.size() && !std::isspace(static_cast<unsigned char>(text[j]))) ++j;
      while (j < text.size() && std::isspace(static_cast<unsigned char>(text[j]))) ++j;
      tokens.push_back(text.substr(i, j - i));
      i = j;
    }
    for (int trial = 0; trial < 150; ++trial) {
      std::vector<std::string> t = tokens;
      std::uniform_int_distribution<std::size_t> pick(0, t.size() - 1);
      const int mode = trial % 3;
      if (mode == 0) {  // swap a few token pairs
        for (int k = 0; k < 1 + trial % 4; ++k) std::swap(t[pick(rng)], t[pick(rng)]);
      } else if (mode == 1) {  // shuffle a window
        const std::size_t a = pick(rng);
        const std::size_t b = std::min(t.size(), a + 2 + trial % 12);
        std::shuffle(t.begin() + a, t.begin() + b, rng);
      } else {  // drop or duplicate a token
        const std::size_t a = pick(rng);
        if (trial % 2) t.erase(t.begin() + a); else t.insert(t.begin() + a, t[pick(rng)]);
      }
      std::string mutated;
      for (const auto& s : t) mutated += s;
      if (trial % 5 == 0) {  // and a byte
        std::uniform_int_distribution<std::size_t> at(0, mutated.size() - 1);
        mutated[at(rng)] = static_cast<char>(std::uniform_int_distribution<int>(0, 255)(rng));
      }
      try {
        const BvhMotion m = parse_bvh(mutated, "shuffled.bvh");
        // Whatever parses must also write and read back identically.
        const BvhMotion again = parse_bvh(bvh_to_string(m), "again.bvh");
        REQUIRE(again.values == m.values);
        ++parsed;
      } catch (const InvalidInput& e) {
        REQUIRE_THAT(e.what(), Catch::StartsWith("shuffled.bvh"));
        ++errors;
      }
    }
  }
  // Most mutations break the file; some (two numbers swapped) do not.
  REQUIRE(errors > parsed);
  REQUIRE(parsed > 0);
}

TEST_CASE("BVH: the writer checks its input and writes nothing on error", "[motion][bvh]") {
  test::ScratchDir dir;
  BvhMotion m = parse_bvh(test::stick_figure_bvh(), "stick.bvh");
  write_bvh(dir / "ok.bvh", m);
  REQUIRE(parse_bvh(read_file_to_string(dir / "ok.bvh"), "ok.bvh").num_frames == 1);

  BvhMotion bad = m;
  bad.values.pop_back();
  REQUIRE_THROWS_WITH(write_bvh(dir / "bad.bvh", bad), Catch::Contains("values, expected frames x channels"));
  REQUIRE_FALSE(std::filesystem::exists(dir / "bad.bvh"));
  bad = m;
  bad.frame_time = 0;
  REQUIRE_THROWS_AS(write_bvh(dir / "bad.bvh", bad), InvalidInput);
  bad = m;
  bad.joints[3].name = bad.joints[2].name;
  REQUIRE_THROWS_WITH(bvh_to_string(bad), Catch::Contains("unique"));
  bad = m;
  bad.joints[5].name = "two words ";
  REQUIRE_THROWS_WITH(bvh_to_string(bad), Catch::Contains("a joint name must be non-empty"));
  bad = m;
  std::swap(bad.joints[1].parent, bad.joints[2].parent);
  REQUIRE_THROWS_AS(bvh_to_string(bad), InvalidInput);
  bad = m;
  bad.joints[2].first_channel += 1;
  REQUIRE_THROWS_WITH(bvh_to_string(bad), Catch::Contains("hierarchy order"));
  bad = m;
  bad.values[4] = std::nan("");
  REQUIRE_THROWS_WITH(bvh_to_string(bad), Catch::Contains("non-finite"));
  REQUIRE_FALSE(std::filesystem::exists(dir / "bad.bvh"));
  // An existing file is left as it was.
  REQUIRE_THROWS_AS(write_bvh(dir / "ok.bvh", bad), InvalidInput);
  REQUIRE(parse_bvh(read_file_to_string(dir / "ok.bvh"), "ok.bvh").num_frames == 1);
}

TEST_CASE("BVH: non-root position channels read as absolute when near OFFSET, relative when near 0",
          "[motion][bvh]") {
  auto chain = [](const std::string& child_positions) {
    return "HIERARCHY\nROOT hips\n{\nOFFSET 0 9 0\nCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation "
           "Yrotation\nJOINT knee\n{\nOFFSET 0.5 -4 0.25\nCHANNELS 6 Xposition Yposition Zposition Zrotation "
           "Xrotation Yrotation\nEnd Site\n{\nOFFSET 0 -4 0\n}\n}\n}\nMOTION\nFrames: 2\nFrame Time: 0.1\n"
           "1 9 2 0 0 0 " + child_positions + " 30 0 0\n1 9 2 0 0 0 " + child_positions + " 0 45 0\n";
  };
  const BvhMotion absolute = parse_bvh(chain("0.5 -4 0.25"), "absolute.bvh");
  REQUIRE(absolute.non_root_positions == PositionChannels::Absolute);
  BvhReadInfo info;
  const BvhMotion relative = parse_bvh(chain("0 0 0"), "relative.bvh", {}, &info);
  REQUIRE(relative.non_root_positions == PositionChannels::Relative);
  REQUIRE(info.non_root_joints_with_positions == 1);
  REQUIRE(info.non_root_positions_detected);
  // Both readings put the knee at its rest offset from the hips.
  for (const BvhMotion* m : {&absolute, &relative})
    for (int f = 0; f < 2; ++f) {
      const JointTrajectories fk = forward_kinematics(*m);
      REQUIRE((fk.position(f, 1) - fk.position(f, 0) - Eigen::Vector3d(0.5, -4, 0.25)).norm() < 1e-12);
    }
  // The reading can be given; a relative displacement is added to OFFSET.
  BvhReadOptions forced;
  forced.non_root_positions = PositionChannels::Relative;
  const BvhMotion moved = parse_bvh(chain("0 1 0"), "moved.bvh", forced, &info);
  REQUIRE(!info.non_root_positions_detected);
  REQUIRE((local_translation(moved, 0, 1) - Eigen::Vector3d(0.5, -3, 0.25)).norm() < 1e-12);
  forced.non_root_positions = PositionChannels::Absolute;
  REQUIRE((local_translation(parse_bvh(chain("0 1 0"), "moved.bvh", forced), 0, 1) - Eigen::Vector3d(0, 1, 0)).norm() <
          1e-12);
  // The root's position channels always replace its OFFSET.
  REQUIRE(local_translation(relative, 0, 0) == Eigen::Vector3d(1, 9, 2));
  // Without non-root position channels: absolute.
  REQUIRE(parse_bvh(test::stick_figure_bvh(), "stick.bvh").non_root_positions == PositionChannels::Absolute);
  REQUIRE(parse_position_channels("relative") == PositionChannels::Relative);
  REQUIRE(std::string(to_string(PositionChannels::Absolute)) == "absolute");
  REQUIRE_THROWS_AS(parse_position_channels("offset"), InvalidInput);
}
