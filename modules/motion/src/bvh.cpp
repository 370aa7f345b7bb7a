#include "tryon/motion/bvh.h"

#include "tryon/core/atomic_file.h"
#include "tryon/core/errors.h"

#include <algorithm>
#include <charconv>
#include <climits>
#include <cstring>
#include <cmath>
#include <ostream>
#include <unordered_map>

namespace tryon::motion {

namespace {

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }
bool is_space_or_newline(char c) { return is_space(c) || c == '\n'; }

char lower(char c) { return (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c; }

bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (lower(a[i]) != lower(b[i])) return false;
  return true;
}

bool istarts_with(std::string_view s, std::string_view prefix) {
  return s.size() >= prefix.size() && iequals(s.substr(0, prefix.size()), prefix);
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_space(s.back())) s.remove_suffix(1);
  return s;
}

// A token for an error message: at most 40 characters, control bytes as '?'.
std::string shown(std::string_view token) {
  if (token.empty()) return "end of file";
  std::string t(token.substr(0, 40));
  for (char& c : t)
    if (static_cast<unsigned char>(c) < 32 || static_cast<unsigned char>(c) > 126) c = '?';
  return "'" + t + (token.size() > 40 ? "...'" : "'");
}

// Parses a whole token as a finite double ("+" allowed); false otherwise.
bool parse_double(std::string_view token, double& value) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  if (token.empty()) return false;
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
  return ec == std::errc() && end == token.data() + token.size() && std::isfinite(value);
}

const Channel kChannels[6] = {Channel::Xposition, Channel::Yposition, Channel::Zposition,
                              Channel::Xrotation, Channel::Yrotation, Channel::Zrotation};

bool parse_channel(std::string_view token, Channel& c) {
  for (Channel candidate : kChannels)
    if (iequals(token, to_string(candidate))) {
      c = candidate;
      return true;
    }
  return false;
}

bool is_keyword(std::string_view t) {
  for (const char* k : {"ROOT", "JOINT", "End", "OFFSET", "CHANNELS", "MOTION", "{", "}", "HIERARCHY"})
    if (iequals(t, k)) return true;
  return false;
}

struct Token {
  std::string_view text;
  int line = 0;
};

class BvhParser {
 public:
  BvhParser(std::string_view text, const std::string& name, const BvhReadOptions& options, BvhReadInfo* info)
      : text_(text), name_(name), options_(options), info_(info) {}

  BvhMotion parse() {
    if (text_.empty()) throw InvalidInput(name_ + ": file is empty");
    const std::size_t nul = text_.find('\0');
    if (nul != std::string_view::npos) {
      const int line = 1 + static_cast<int>(std::count(text_.begin(), text_.begin() + nul, '\n'));
      fail(line, "binary data (NUL byte): not a BVH text file");
    }
    parse_hierarchy();
    parse_motion();
    motion_.non_root_positions =
        options_.non_root_positions ? *options_.non_root_positions : detect_position_channels(motion_);
    if (info_) {
      info_->non_root_joints_with_positions = count_non_root_joints_with_positions(motion_);
      info_->non_root_positions_detected = !options_.non_root_positions && info_->non_root_joints_with_positions > 0;
    }
    return std::move(motion_);
  }

 private:
  [[noreturn]] void fail(int line, const std::string& what) const {
    throw InvalidInput(name_ + ":" + std::to_string(line) + ": " + what);
  }

  void skip_space() {
    while (pos_ < text_.size() && is_space_or_newline(text_[pos_])) {
      if (text_[pos_] == '\n') ++line_;
      ++pos_;
    }
  }

  // At the end of the file the token is empty and its line the last token's.
  Token next_token() {
    skip_space();
    const std::size_t start = pos_;
    while (pos_ < text_.size() && !is_space_or_newline(text_[pos_])) ++pos_;
    if (pos_ == start) return {{}, last_token_line_};
    last_token_line_ = line_;
    return {text_.substr(start, pos_ - start), line_};
  }

  // The rest of the current line (trimmed), not consuming the line end.
  std::string_view rest_of_line() {
    const std::size_t start = pos_;
    while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
    return trim(text_.substr(start, pos_ - start));
  }

  std::string describe(int joint) const {
    const BvhJoint& j = motion_.joints[joint];
    return (j.parent < 0 ? "ROOT " : "JOINT ") + j.name;
  }

  double read_number(const std::string& what) {
    const Token t = next_token();
    double v = 0;
    if (!parse_double(t.text, v)) {
      if (t.text.empty()) fail(t.line, "expected a number (" + what + "), found end of file");
      fail(t.line, "expected a finite number (" + what + "), found " + shown(t.text));
    }
    return v;
  }

  Eigen::Vector3d read_offset(const std::string& owner) {
    Eigen::Vector3d o;
    o.x() = read_number("x of the OFFSET of " + owner);
    o.y() = read_number("y of the OFFSET of " + owner);
    o.z() = read_number("z of the OFFSET of " + owner);
    return o;
  }

  // After ROOT or JOINT (keyword on line `line`): the name, then '{'.
  int open_joint(const char* keyword, int parent, int line) {
    std::string_view name = rest_of_line();
    bool opened = false;
    if (!name.empty() && name.back() == '{') {
      opened = true;
      name = trim(name.substr(0, name.size() - 1));
    }
    if (name.empty()) fail(line, std::string("expected a joint name after ") + keyword);
    if (name.back() == '{') fail(line, "more than one '{' after " + std::string(keyword) + " " + std::string(name));
    const std::string joint_name(name);
    const auto [it, inserted] = name_line_.emplace(joint_name, line);
    if (!inserted)
      fail(line, "second joint named " + shown(joint_name) + " (the first is on line " +
                     std::to_string(it->second) + "): joint names must be unique");
    BvhJoint joint;
    joint.name = joint_name;
    joint.parent = parent;
    joint.first_channel = motion_.num_channels;  // also right for a joint without a CHANNELS line
    motion_.joints.push_back(std::move(joint));
    const int index = static_cast<int>(motion_.joints.size()) - 1;
    if (!opened) {
      const Token brace = next_token();
      if (brace.text != "{")
        fail(brace.line, "expected '{' after " + describe(index) + ", found " + shown(brace.text));
    }
    return index;
  }

  void read_channels(int joint, bool& has_channels, int line) {
    const std::string owner = describe(joint);
    if (has_channels) fail(line, "second CHANNELS line in " + owner);
    has_channels = true;
    const Token count_token = next_token();
    int count = -1;
    {
      const auto [end, ec] =
          std::from_chars(count_token.text.data(), count_token.text.data() + count_token.text.size(), count);
      if (ec != std::errc() || end != count_token.text.data() + count_token.text.size() || count < 0 || count > 6)
        fail(count_token.line, "expected the number of channels (0 to 6) after CHANNELS in " + owner + ", found " +
                                   shown(count_token.text));
    }
    BvhJoint& j = motion_.joints[joint];
    j.first_channel = motion_.num_channels;
    bool seen[6] = {false, false, false, false, false, false};
    for (int k = 0; k < count; ++k) {
      const Token t = next_token();
      Channel c;
      if (!parse_channel(t.text, c)) {
        if (t.text.empty() || is_keyword(t.text))
          fail(t.line, "CHANNELS " + std::to_string(count) + " in " + owner + " lists " + std::to_string(k) +
                           " channel" + (k == 1 ? "" : "s") + ", then " + shown(t.text) + ": expected " +
                           std::to_string(count));
        fail(t.line, "unknown channel " + shown(t.text) + " in " + owner +
                         " (expected Xposition, Yposition, Zposition, Xrotation, Yrotation or Zrotation)");
      }
      if (seen[static_cast<int>(c)])
        fail(t.line, std::string("channel ") + to_string(c) + " appears twice in the CHANNELS of " + owner);
      seen[static_cast<int>(c)] = true;
      j.channels.push_back(c);
    }
    motion_.num_channels += count;
  }

  void read_end_site(int joint, int line) {
    const std::string owner = describe(joint);
    BvhJoint& j = motion_.joints[joint];
    if (j.has_end_site) fail(line, owner + " has a second End Site");
    // "End Site" (two words, the second one may carry the brace).
    const Token site = next_token();
    std::string_view rest;
    if (iequals(site.text, "Site")) {
      rest = rest_of_line();
    } else if (iequals(site.text, "Site{")) {
      rest = "{";
    } else {
      fail(site.line, "expected 'Site' after 'End' in " + owner + ", found " + shown(site.text));
    }
    if (rest.empty()) {
      const Token brace = next_token();
      if (brace.text != "{")
        fail(brace.line, "expected '{' after End Site in " + owner + ", found " + shown(brace.text));
    } else if (rest != "{") {
      fail(site.line, "expected '{' after End Site in " + owner + ", found " + shown(rest));
    }
    bool has_offset = false;
    for (;;) {
      const Token t = next_token();
      if (iequals(t.text, "OFFSET")) {
        if (has_offset) fail(t.line, "second OFFSET in the End Site of " + owner);
        j.end_site = read_offset("the End Site of " + owner);
        has_offset = true;
      } else if (t.text == "}") {
        if (!has_offset) fail(t.line, "the End Site of " + owner + " has no OFFSET (expected 'OFFSET x y z' before '}')");
        j.has_end_site = true;
        return;
      } else if (t.text.empty()) {
        fail(t.line, "unexpected end of file in the End Site of " + owner + " (opened on line " +
                         std::to_string(line) + "): missing '}'");
      } else {
        fail(t.line, "expected 'OFFSET' or '}' in the End Site of " + owner + ", found " + shown(t.text));
      }
    }
  }

  void parse_hierarchy() {
    line_ = 1;
    const Token h = next_token();
    if (!iequals(h.text, "HIERARCHY"))
      fail(h.line, "expected 'HIERARCHY' at the start of a BVH file, found " + shown(h.text));
    const Token root = next_token();
    if (!iequals(root.text, "ROOT"))
      fail(root.line, "expected 'ROOT' after HIERARCHY, found " + shown(root.text));

    struct Open {
      int joint;
      int line;
      bool has_offset = false;
      bool has_channels = false;
      bool has_children = false;
    };
    std::vector<Open> stack;
    stack.push_back({open_joint("ROOT", -1, root.line), root.line});
    int root_closed_line = 0;
    while (!stack.empty()) {
      Open& top = stack.back();
      const Token t = next_token();
      if (iequals(t.text, "OFFSET")) {
        if (top.has_offset) fail(t.line, "second OFFSET in " + describe(top.joint));
        const Eigen::Vector3d o = read_offset(describe(top.joint));
        motion_.joints[top.joint].offset = o;
        top.has_offset = true;
      } else if (iequals(t.text, "CHANNELS")) {
        if (top.has_children)
          fail(t.line, "the CHANNELS of " + describe(top.joint) + " must come before its JOINT and End Site blocks");
        read_channels(top.joint, top.has_channels, t.line);
      } else if (iequals(t.text, "JOINT")) {
        const int parent = top.joint;
        top.has_children = true;
        stack.push_back({open_joint("JOINT", parent, t.line), t.line});
      } else if (iequals(t.text, "End")) {
        top.has_children = true;
        read_end_site(top.joint, t.line);
      } else if (t.text == "}") {
        if (!top.has_offset)
          fail(t.line, describe(top.joint) + " has no OFFSET (expected 'OFFSET x y z' before '}')");
        root_closed_line = t.line;
        stack.pop_back();
      } else if (t.text.empty()) {
        fail(t.line, "unexpected end of file inside " + describe(top.joint) + " (opened on line " +
                         std::to_string(top.line) + "): missing '}'");
      } else if (iequals(t.text, "MOTION") || iequals(t.text, "ROOT")) {
        fail(t.line, "unexpected " + shown(t.text) + " inside " + describe(top.joint) + " (opened on line " +
                         std::to_string(top.line) + "): missing '}'");
      } else {
        fail(t.line, "expected 'OFFSET', 'CHANNELS', 'JOINT', 'End Site' or '}' in " + describe(top.joint) +
                         ", found " + shown(t.text));
      }
    }
    const Token m = next_token();
    if (iequals(m.text, "ROOT")) {
      const std::string_view second = rest_of_line();
      fail(m.line, "second ROOT " + shown(second) + ": a BVH file must have exactly one skeleton (ROOT " +
                       motion_.joints[0].name + " ended on line " + std::to_string(root_closed_line) + ")");
    }
    if (!iequals(m.text, "MOTION"))
      fail(m.line, "expected 'MOTION' after the hierarchy (ROOT " + motion_.joints[0].name + " ended on line " +
                       std::to_string(root_closed_line) + "), found " + shown(m.text));
  }

  // "Frames: N" or "Frame Time: t": the text after the label and its colon.
  std::string_view labelled_line(const std::vector<std::string_view>& words, const char* expected, int& line) {
    skip_space();
    line = line_;
    const std::string_view whole = rest_of_line();
    std::string_view s = whole;
    for (std::string_view w : words) {
      s = trim(s);
      if (!istarts_with(s, w)) fail(line, std::string("expected '") + expected + "', found " + shown(whole));
      s.remove_prefix(w.size());
    }
    s = trim(s);
    if (s.empty() || s.front() != ':') fail(line, std::string("expected '") + expected + "', found " + shown(whole));
    s.remove_prefix(1);
    return trim(s);
  }

  void parse_motion() {
    int frames_line = 0, time_line = 0;
    const std::string_view frames_text = labelled_line({"Frames"}, "Frames: N", frames_line);
    long long frames = -1;
    {
      const auto [end, ec] = std::from_chars(frames_text.data(), frames_text.data() + frames_text.size(), frames);
      if (ec != std::errc() || end != frames_text.data() + frames_text.size() || frames < 0 || frames > INT_MAX)
        fail(frames_line, "expected a whole number of frames >= 0 after 'Frames:', found " + shown(frames_text));
    }
    const std::string_view time_text = labelled_line({"Frame", "Time"}, "Frame Time: seconds", time_line);
    double frame_time = 0;
    if (!parse_double(time_text, frame_time))
      fail(time_line, "expected a number of seconds after 'Frame Time:', found " + shown(time_text));
    if (!(frame_time > 0))
      fail(time_line, "the frame time must be > 0 seconds, found " + shown(time_text));
    motion_.num_frames = static_cast<int>(frames);
    motion_.frame_time = frame_time;

    const int C = motion_.num_channels;
    if (C == 0 && frames > 0)
      fail(frames_line, "the hierarchy has no channels, so there is no motion for 'Frames: " + std::to_string(frames) +
                            "' (expected 'Frames: 0')");
    // Reserve what the declared count needs, but never more than the text can hold.
    const std::size_t remaining = text_.size() - std::min(pos_, text_.size());
    const std::size_t max_frames = C > 0 ? remaining / (2 * static_cast<std::size_t>(C)) + 1 : 0;
    motion_.values.reserve(std::min<std::size_t>(static_cast<std::size_t>(frames), max_frames) * C);

    int frame = 0;       // frames of data seen (stored or extra)
    int first_extra_line = 0;
    const char* const end = text_.data() + text_.size();
    const char* p = text_.data() + std::min(pos_, text_.size());
    int line = line_;
    while (p < end) {
      // p is at a line start (or at the rest of the "Frame Time" line, which is empty).
      const char* eol = static_cast<const char*>(std::memchr(p, '\n', static_cast<std::size_t>(end - p)));
      if (!eol) eol = end;
      int count = 0;
      const bool is_extra = frame >= frames;
      const std::size_t row_start = motion_.values.size();
      const char* q = p;
      for (;;) {
        while (q < eol && is_space(*q)) ++q;
        if (q >= eol) break;
        if (count == 0) {
          if (is_extra && (options_.strict_frame_count || C == 0))
            fail(line, "more frames than 'Frames: " + std::to_string(frames) + "' (line " +
                           std::to_string(frames_line) + ") announced: frame " + std::to_string(frame + 1) +
                           " starts here");
          if (!is_extra) motion_.values.resize(row_start + C);
        }
        const char* token_start = q;
        if (*q == '+') ++q;
        double v = 0;
        const auto [after, ec] = std::from_chars(q, eol, v);
        if (ec != std::errc() || (after < eol && !is_space(*after)) || !std::isfinite(v) || after == q) {
          const char* token_end = token_start;
          while (token_end < eol && !is_space(*token_end)) ++token_end;
          fail(line, "frame " + std::to_string(frame + 1) + ", value " + std::to_string(count + 1) + ": " +
                         shown(std::string_view(token_start, static_cast<std::size_t>(token_end - token_start))) +
                         " is not a finite number");
        }
        if (count < C && !is_extra) motion_.values[row_start + count] = v;
        ++count;
        q = after;
      }
      if (count > 0) {
        if (count != C)
          fail(line, "frame " + std::to_string(frame + 1) + " has " + std::to_string(count) + " value" +
                         (count == 1 ? "" : "s") + ", expected " + std::to_string(C) + " (one per channel)");
        if (is_extra && first_extra_line == 0) first_extra_line = line;
        ++frame;
      }
      p = eol + 1;
      ++line;
    }
    if (C > 0 && frame < frames)
      fail(frames_line, "'Frames: " + std::to_string(frames) + "' but the file has " + std::to_string(frame) +
                            " frame" + (frame == 1 ? "" : "s") + " of data");
    if (C > 0 && frame > frames && info_) {
      const int extra = frame - static_cast<int>(frames);
      info_->extra_frames_ignored = extra;
      info_->warnings.push_back(name_ + ":" + std::to_string(first_extra_line) + ": " + std::to_string(extra) +
                                " frame" + (extra == 1 ? "" : "s") + " of data after the " + std::to_string(frames) +
                                " announced by 'Frames:' (line " + std::to_string(frames_line) + ") ignored");
    }
    if (C == 0) motion_.values.clear();
  }

  std::string_view text_;
  std::string name_;
  std::size_t pos_ = 0;
  int line_ = 1;
  int last_token_line_ = 1;
  BvhReadOptions options_;
  BvhReadInfo* info_;
  BvhMotion motion_;
  std::unordered_map<std::string, int> name_line_;
};

void append_number(std::string& out, double value, int decimals) {
  char buffer[64];
  std::to_chars_result r;
  if (decimals < 0)
    r = std::to_chars(buffer, buffer + sizeof buffer, value);
  else
    r = std::to_chars(buffer, buffer + sizeof buffer, value, std::chars_format::fixed, decimals);
  if (r.ec != std::errc()) {  // |value| too large for fixed notation in the buffer
    r = std::to_chars(buffer, buffer + sizeof buffer, value);
    TRYON_ASSERT(r.ec == std::errc(), "to_chars failed");
  }
  out.append(buffer, r.ptr);
}

}  // namespace

const char* to_string(Channel c) {
  switch (c) {
    case Channel::Xposition: return "Xposition";
    case Channel::Yposition: return "Yposition";
    case Channel::Zposition: return "Zposition";
    case Channel::Xrotation: return "Xrotation";
    case Channel::Yrotation: return "Yrotation";
    case Channel::Zrotation: return "Zrotation";
  }
  return "?";
}

const char* to_string(PositionChannels p) { return p == PositionChannels::Absolute ? "absolute" : "relative"; }

PositionChannels parse_position_channels(const std::string& text) {
  if (text == "absolute") return PositionChannels::Absolute;
  if (text == "relative") return PositionChannels::Relative;
  throw InvalidInput("position channel reading '" + text + "' is not 'absolute' or 'relative'");
}

PositionChannels detect_position_channels(const BvhMotion& m) {
  double absolute_cost = 0, relative_cost = 0;
  for (std::size_t j = 1; j < m.joints.size(); ++j) {
    const BvhJoint& joint = m.joints[j];
    for (std::size_t k = 0; k < joint.channels.size(); ++k) {
      const Channel c = joint.channels[k];
      if (is_rotation(c)) continue;
      const double rest = joint.offset[axis_of(c)];
      for (int f = 0; f < m.num_frames; ++f) {
        const double v = m.value(f, joint.first_channel + static_cast<int>(k));
        absolute_cost += std::abs(v - rest);
        relative_cost += std::abs(v);
      }
    }
  }
  return relative_cost < absolute_cost ? PositionChannels::Relative : PositionChannels::Absolute;
}

int count_non_root_joints_with_positions(const BvhMotion& m) {
  int count = 0;
  for (std::size_t j = 1; j < m.joints.size(); ++j)
    count += std::any_of(m.joints[j].channels.begin(), m.joints[j].channels.end(),
                         [](Channel c) { return !is_rotation(c); });
  return count;
}

int BvhMotion::find_joint(std::string_view name) const {
  for (std::size_t j = 0; j < joints.size(); ++j)
    if (joints[j].name == name) return static_cast<int>(j);
  return -1;
}

std::vector<int> BvhMotion::children(int j) const {
  std::vector<int> c;
  for (std::size_t k = 0; k < joints.size(); ++k)
    if (joints[k].parent == j) c.push_back(static_cast<int>(k));
  return c;
}

BvhMotion parse_bvh(std::string_view text, const std::string& name, const BvhReadOptions& options,
                    BvhReadInfo* info) {
  if (info) *info = BvhReadInfo{};
  return BvhParser(text, name, options, info).parse();
}

BvhMotion read_bvh(const std::filesystem::path& path, const BvhReadOptions& options, BvhReadInfo* info) {
  const std::string text = read_file_to_string(path);
  return parse_bvh(text, path.string(), options, info);
}

void check_bvh(const BvhMotion& m) {
  if (m.joints.empty()) throw InvalidInput("BVH motion has no joints");
  std::unordered_map<std::string, int> names;
  std::vector<int> path;  // ancestors of the previous joint, root first
  int column = 0;
  for (std::size_t j = 0; j < m.joints.size(); ++j) {
    const BvhJoint& joint = m.joints[j];
    const std::string which = "joint " + std::to_string(j) + " ('" + joint.name + "')";
    const std::string_view trimmed = trim(joint.name);
    if (trimmed.empty() || trimmed.size() != joint.name.size() || joint.name.find('\n') != std::string::npos ||
        joint.name.back() == '{')
      throw InvalidInput(which + ": a joint name must be non-empty, on one line, without surrounding spaces "
                                 "or a trailing '{'");
    if (!names.emplace(joint.name, static_cast<int>(j)).second)
      throw InvalidInput(which + ": joint names must be unique");
    if (j == 0) {
      if (joint.parent != -1) throw InvalidInput(which + ": joint 0 must be the root (parent -1)");
    } else {
      if (joint.parent < 0) throw InvalidInput(which + ": a second root; a BVH file has exactly one");
      while (!path.empty() && path.back() != joint.parent) path.pop_back();
      if (path.empty())
        throw InvalidInput(which + ": joints must be in depth-first order (parent " + std::to_string(joint.parent) +
                           " is not an ancestor of the previous joint)");
    }
    path.push_back(static_cast<int>(j));
    if (!joint.offset.allFinite() || (joint.has_end_site && !joint.end_site.allFinite()))
      throw InvalidInput(which + ": offsets must be finite");
    if (joint.channels.size() > 6) throw InvalidInput(which + ": more than 6 channels");
    bool seen[6] = {false, false, false, false, false, false};
    for (Channel c : joint.channels) {
      if (static_cast<int>(c) > 5 || seen[static_cast<int>(c)])
        throw InvalidInput(which + ": a channel is invalid or repeated");
      seen[static_cast<int>(c)] = true;
    }
    if (joint.first_channel != column)
      throw InvalidInput(which + ": first_channel is " + std::to_string(joint.first_channel) + ", expected " +
                         std::to_string(column) + " (channels are numbered in hierarchy order)");
    column += static_cast<int>(joint.channels.size());
  }
  if (m.num_channels != column)
    throw InvalidInput("num_channels is " + std::to_string(m.num_channels) + ", the joints have " +
                       std::to_string(column));
  if (m.num_frames < 0) throw InvalidInput("negative frame count");
  if (m.num_frames > 0 && m.num_channels == 0) throw InvalidInput("frames without any channel");
  if (!(m.frame_time > 0) || !std::isfinite(m.frame_time))
    throw InvalidInput("the frame time must be a finite number > 0 seconds");
  const std::size_t expected = static_cast<std::size_t>(m.num_frames) * m.num_channels;
  if (m.values.size() != expected)
    throw InvalidInput("the motion has " + std::to_string(m.values.size()) + " values, expected frames x channels = " +
                       std::to_string(expected));
  for (std::size_t i = 0; i < m.values.size(); ++i)
    if (!std::isfinite(m.values[i]))
      throw InvalidInput("frame " + std::to_string(i / std::max(1, m.num_channels) + 1) + " has a non-finite value");
}

std::string bvh_to_string(const BvhMotion& m, const BvhWriteOptions& options) {
  check_bvh(m);
  const int decimals = options.decimals;
  std::string out;
  out.reserve(m.joints.size() * 96 + m.values.size() * (decimals < 0 ? 12 : decimals + 5) + 64);
  out += "HIERARCHY\n";
  const int n = static_cast<int>(m.joints.size());
  std::vector<std::vector<int>> children(n);
  for (int j = 1; j < n; ++j) children[m.joints[j].parent].push_back(j);
  auto indent = [&out](int depth) { out.append(static_cast<std::size_t>(depth), '\t'); };
  auto offset_line = [&](int depth, const Eigen::Vector3d& o) {
    indent(depth);
    out += "OFFSET";
    for (int k = 0; k < 3; ++k) {
      out += ' ';
      append_number(out, o[k], decimals);
    }
    out += '\n';
  };
  // Depth-first, children in index order: the order check_bvh guarantees is the file order.
  struct Item {
    int joint;
    int depth;
    bool closing;
  };
  std::vector<Item> stack = {{0, 0, false}};
  while (!stack.empty()) {
    const Item it = stack.back();
    stack.pop_back();
    const BvhJoint& j = m.joints[it.joint];
    if (it.closing) {
      if (j.has_end_site) {
        indent(it.depth + 1);
        out += "End Site\n";
        indent(it.depth + 1);
        out += "{\n";
        offset_line(it.depth + 2, j.end_site);
        indent(it.depth + 1);
        out += "}\n";
      }
      indent(it.depth);
      out += "}\n";
      continue;
    }
    indent(it.depth);
    out += it.joint == 0 ? "ROOT " : "JOINT ";
    out += j.name;
    out += '\n';
    indent(it.depth);
    out += "{\n";
    offset_line(it.depth + 1, j.offset);
    indent(it.depth + 1);
    out += "CHANNELS ";
    out += std::to_string(j.channels.size());
    for (Channel c : j.channels) {
      out += ' ';
      out += to_string(c);
    }
    out += '\n';
    stack.push_back({it.joint, it.depth, true});
    for (auto c = children[it.joint].rbegin(); c != children[it.joint].rend(); ++c)
      stack.push_back({*c, it.depth + 1, false});
  }
  out += "MOTION\nFrames: ";
  out += std::to_string(m.num_frames);
  out += "\nFrame Time: ";
  append_number(out, m.frame_time, -1);
  out += '\n';
  for (int f = 0; f < m.num_frames; ++f) {
    for (int c = 0; c < m.num_channels; ++c) {
      if (c) out += ' ';
      append_number(out, m.value(f, c), decimals);
    }
    out += '\n';
  }
  return out;
}

void write_bvh(const std::filesystem::path& path, const BvhMotion& motion, const BvhWriteOptions& options) {
  const std::string text = bvh_to_string(motion, options);
  write_file_atomically(path, [&text](std::ostream& out) { out.write(text.data(), static_cast<std::streamsize>(text.size())); });
}

}  // namespace tryon::motion
