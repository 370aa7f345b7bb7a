// tryon motion info | skeleton, and tryon retarget: BVH motion onto our skeleton.
#include "cli_common.h"

#include "tryon/core/errors.h"
#include "tryon/motion/bvh.h"
#include "tryon/motion/conventions.h"
#include "tryon/motion/joint_mapping.h"
#include "tryon/motion/retarget.h"
#include "tryon/motion/skeleton.h"

#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

namespace tryon::app {

namespace {

using namespace tryon::motion;

std::string channel_list(const BvhJoint& j) {
  std::string s;
  for (Channel c : j.channels) s += (s.empty() ? "" : " ") + std::string(to_string(c));
  return s;
}

// The BVH joints between a mapped joint of ours and its mapped parent: composed into it.
nlohmann::json mapping_to_json(const JointMapping& map, const BvhMotion& m, const Skeleton& ours) {
  nlohmann::json j = nlohmann::json::array();
  for (int k = 0; k < ours.num_joints(); ++k) {
    const int s = map.source[k];
    j.push_back({{"joint", ours.joints[k].name},
                 {"role", to_string(ours.joints[k].role)},
                 {"side", to_string(ours.joints[k].side)},
                 {"bvh_joint", s < 0 ? nlohmann::json(nullptr) : nlohmann::json(m.joints[s].name)},
                 {"origin", to_string(map.origin[k])}});
  }
  return j;
}

std::vector<std::string> unmapped_bvh_joints(const JointMapping& map, const BvhMotion& m) {
  std::vector<bool> used(m.joints.size(), false);
  for (int s : map.source)
    if (s >= 0) used[s] = true;
  std::vector<std::string> names;
  for (std::size_t j = 0; j < m.joints.size(); ++j)
    if (!used[j]) names.push_back(m.joints[j].name);
  return names;
}

nlohmann::json conventions_to_json(const SourceConventions& c) {
  return {{"up_axis", axis_name(c.up)},
          {"up_detected", c.up_detected},
          {"left_axis", axis_name(c.left)},
          {"facing_axis", axis_name(c.facing)},
          {"height_units", c.height_units},
          {"units", c.unit_name},
          {"units_detected", c.unit_detected},
          {"metres_per_unit", c.unit_m > 0 ? nlohmann::json(c.unit_m) : nlohmann::json(nullptr)}};
}

struct MotionInfoOptions {
  std::string path;
  std::string mapping_file;
  std::string up = "auto";
  double unit_m = 0;
  bool strict = false;
  bool json = false;
  std::string position_channels = "auto";
};

// How the non-root position channels were read, for the report: "absolute
// (detected)", "relative (given)", or "none" without such channels.
struct PositionReading {
  std::string text;
  nlohmann::json json;
};

BvhMotion read_motion(const std::string& path, bool strict, const std::string& position_channels,
                      std::vector<std::string>& warnings, PositionReading& reading) {
  BvhReadOptions ro;
  ro.strict_frame_count = strict;
  if (position_channels != "auto") ro.non_root_positions = parse_position_channels(position_channels);
  BvhReadInfo info;
  BvhMotion m = read_bvh(path, ro, &info);
  for (const std::string& w : info.warnings) log_warning(w);
  warnings = info.warnings;
  const std::string how = to_string(m.non_root_positions);
  const std::string origin = info.non_root_positions_detected ? "detected" : "given";
  reading.json = {{"joints", info.non_root_joints_with_positions},
                  {"reading", info.non_root_joints_with_positions > 0 ? nlohmann::json(how) : nlohmann::json(nullptr)},
                  {"detected", info.non_root_positions_detected}};
  reading.text = info.non_root_joints_with_positions == 0
                     ? "none"
                     : std::to_string(info.non_root_joints_with_positions) + " joints, read as " + how + " (" +
                           origin + (m.non_root_positions == PositionChannels::Relative
                                         ? ": added to OFFSET, as in MakeHuman's pose files)"
                                         : ": replacing OFFSET)");
  return m;
}

const char* kPositionChannelsHelp =
    "Non-root position channels: auto (default: the reading that keeps the joints nearer their OFFSET), absolute "
    "(replace OFFSET), relative (added to OFFSET, MakeHuman's pose files)";

int run_motion_info(const MotionInfoOptions& o, const GlobalOptions& global) {
  PathChecks().input("BVH", o.path).input("--mapping", o.mapping_file).check();
  log_info(global, "reading " + o.path);
  std::vector<std::string> warnings;
  PositionReading reading;
  const BvhMotion m = read_motion(o.path, o.strict, o.position_channels, warnings, reading);
  const Skeleton& ours = human_skeleton();
  JointMapping map = automatic_joint_mapping(m, ours);
  if (!o.mapping_file.empty()) apply_mapping_overrides(map, m, ours, std::filesystem::path(o.mapping_file));
  ConventionOptions co;
  co.up = parse_up_axis(o.up);
  co.unit_m = o.unit_m;
  const SourceConventions conv = detect_conventions(m, map, ours, co);
  std::string mapping_problem;
  try {
    check_joint_mapping(map, m, ours);
  } catch (const InvalidInput& e) {
    mapping_problem = e.what();
  }
  int rotation_channels = 0, position_channels = 0;
  for (const BvhJoint& j : m.joints)
    for (Channel c : j.channels) (is_rotation(c) ? rotation_channels : position_channels)++;
  int end_sites = 0;
  for (const BvhJoint& j : m.joints) end_sites += j.has_end_site ? 1 : 0;

  if (o.json) {
    nlohmann::json joints = nlohmann::json::array();
    for (const BvhJoint& j : m.joints)
      joints.push_back({{"name", j.name},
                        {"parent", j.parent < 0 ? nlohmann::json(nullptr) : nlohmann::json(m.joints[j.parent].name)},
                        {"offset", {j.offset.x(), j.offset.y(), j.offset.z()}},
                        {"channels", channel_list(j)},
                        {"end_site", j.has_end_site}});
    nlohmann::json out = {{"file", o.path},
                          {"joints", m.joints.size()},
                          {"end_sites", end_sites},
                          {"channels", m.num_channels},
                          {"rotation_channels", rotation_channels},
                          {"position_channels", position_channels},
                          {"frames", m.num_frames},
                          {"frame_time", m.frame_time},
                          {"fps", m.frames_per_second()},
                          {"duration_s", m.duration_seconds()},
                          {"non_root_position_channels", reading.json},
                          {"conventions", conventions_to_json(conv)},
                          {"mapping", mapping_to_json(map, m, ours)},
                          {"mapped_joints", map.num_mapped()},
                          {"unmapped_bvh_joints", unmapped_bvh_joints(map, m)},
                          {"mapping_usable", mapping_problem.empty()},
                          {"mapping_problem", mapping_problem},
                          {"warnings", warnings},
                          {"hierarchy", joints}};
    std::cout << out.dump(2) << "\n";
    return 0;
  }
  std::cout << o.path << "\n";
  std::cout << "  joints " << m.joints.size() << " (" << end_sites << " End Sites), channels " << m.num_channels
            << " (" << rotation_channels << " rotation, " << position_channels << " position)\n";
  std::cout << std::setprecision(6) << "  frames " << m.num_frames << ", frame time " << m.frame_time << " s ("
            << m.frames_per_second() << " fps), duration " << m.duration_seconds() << " s\n";
  std::cout << "  position channels below the root: " << reading.text << "\n";
  std::cout << "  up " << axis_name(conv.up) << (conv.up_detected ? " (detected)" : " (given or default)")
            << ", left " << axis_name(conv.left) << ", facing " << axis_name(conv.facing) << "\n";
  std::cout << "  rest height " << conv.height_units << " units; units " << conv.unit_name;
  if (conv.unit_m > 0) std::cout << " (" << conv.unit_m << " m per unit, height " << conv.height_units * conv.unit_m << " m)";
  std::cout << "\n  hierarchy:\n";
  std::vector<int> depth(m.joints.size(), 0);
  for (std::size_t j = 0; j < m.joints.size(); ++j) {
    if (m.joints[j].parent >= 0) depth[j] = depth[m.joints[j].parent] + 1;
    std::cout << "    " << std::string(2 * depth[j], ' ') << m.joints[j].name << " [" << channel_list(m.joints[j])
              << "]" << (m.joints[j].has_end_site ? " +End Site" : "") << "\n";
  }
  std::cout << "  mapping onto our skeleton (" << map.num_mapped() << " of " << ours.num_joints() << " joints):\n";
  for (int k = 0; k < ours.num_joints(); ++k) {
    const int s = map.source[k];
    std::cout << "    " << std::left << std::setw(11) << ours.joints[k].name << std::right << " <- "
              << (s < 0 ? std::string("(unmapped)") : m.joints[s].name)
              << (map.origin[k] == MappingOrigin::Override ? " (override)" : "") << "\n";
  }
  const auto unmapped = unmapped_bvh_joints(map, m);
  std::cout << "  BVH joints composed into their mapped child or ignored: " << unmapped.size();
  for (std::size_t i = 0; i < unmapped.size(); ++i) std::cout << (i ? ", " : ": ") << unmapped[i];
  std::cout << "\n";
  if (!mapping_problem.empty()) std::cout << "  the mapping cannot drive our skeleton: " << mapping_problem << "\n";
  return 0;
}

struct SkeletonOptions {
  std::string makehuman;
  std::string out;
};

int run_motion_skeleton(const SkeletonOptions& o, const GlobalOptions& global) {
  PathChecks().input("--makehuman", o.makehuman).output("--out", o.out, {"json"}).check();
  log_info(global, "reading " + o.makehuman);
  const Skeleton s = skeleton_from_makehuman(o.makehuman);
  write_skeleton(o.out, s);
  log_info(global, "wrote " + o.out + ": " + std::to_string(s.num_joints()) + " joints, leg length " +
                       std::to_string(leg_length(s)) + " m");
  return 0;
}

struct RetargetCliOptions {
  std::string path;
  std::string skeleton;
  std::string out;
  std::string mapping_file;
  std::string up = "auto";
  double unit_m = 0;
  double root_scale = 0;
  std::string rest_alignment = "relative";
  std::string order = "ZXY";
  int decimals = 6;
  bool strict = false;
  bool json = false;
  std::string position_channels = "auto";
};

int run_retarget(const RetargetCliOptions& o, const GlobalOptions& global) {
  // Every input is read and checked before anything is written.
  PathChecks()
      .input("BVH", o.path)
      .input("--skeleton", o.skeleton)
      .input("--mapping", o.mapping_file)
      .output("--out", o.out, {"bvh"})
      .check();
  const RetargetOptions options = [&] {
    RetargetOptions r;
    r.conventions.up = parse_up_axis(o.up);
    r.conventions.unit_m = o.unit_m;
    r.root_scale = o.root_scale;
    r.rest_alignment = parse_rest_alignment(o.rest_alignment);
    return r;
  }();
  const EulerOrder order = parse_euler_order(o.order);
  log_info(global, "reading " + o.path);
  std::vector<std::string> warnings;
  PositionReading reading;
  const BvhMotion m = read_motion(o.path, o.strict, o.position_channels, warnings, reading);
  const Skeleton ours = read_skeleton(o.skeleton);
  JointMapping map = automatic_joint_mapping(m, ours);
  if (!o.mapping_file.empty()) apply_mapping_overrides(map, m, ours, std::filesystem::path(o.mapping_file));
  const RetargetedMotion r = retarget(m, ours, map, options);
  BvhWriteOptions wo;
  wo.decimals = o.decimals;
  write_bvh(o.out, retargeted_to_bvh(r, order), wo);
  log_info(global, "wrote " + o.out + ": " + std::to_string(r.num_frames) + " frames, " +
                       std::to_string(map.num_mapped()) + " of " + std::to_string(ours.num_joints()) +
                       " joints mapped, root scale " + std::to_string(r.root_scale));
  if (o.json) {
    nlohmann::json out = {{"input", o.path},
                          {"skeleton", o.skeleton},
                          {"output", o.out},
                          {"frames", r.num_frames},
                          {"frame_time", r.frame_time},
                          {"rest_alignment", to_string(options.rest_alignment)},
                          {"rotation_order", to_string(order)},
                          {"root_scale", r.root_scale},
                          {"source_leg_length_units", r.source_leg_length},
                          {"our_leg_length_m", r.our_leg_length},
                          {"conventions", conventions_to_json(r.conventions)},
                          {"non_root_position_channels", reading.json},
                          {"mapping", mapping_to_json(map, m, ours)},
                          {"unmapped_bvh_joints", unmapped_bvh_joints(map, m)},
                          {"warnings", warnings}};
    std::cout << out.dump(2) << "\n";
  }
  return 0;
}

}  // namespace

Subcommand register_motion(CLI::App& app, const GlobalOptions& global) {
  CLI::App* cmd = app.add_subcommand("motion", "BVH motion files: report (info) and our skeleton file (skeleton)");
  cmd->require_subcommand(1);

  auto info = std::make_shared<MotionInfoOptions>();
  CLI::App* info_cmd = cmd->add_subcommand(
      "info", "Joints, channels, frames, fps, duration, detected up axis and units, and the joint mapping found");
  info_cmd->add_option("BVH", info->path, "Motion file (.bvh)")->required();
  info_cmd->add_option("--mapping", info->mapping_file,
                       "JSON file overriding the automatic mapping: {\"mapping\": {\"l_elbow\": \"LeftForeArm\"}}");
  info_cmd->add_option("--up", info->up, "Source up axis: auto (default), y, z, -y, -z, x, -x");
  info_cmd->add_option("--units", info->unit_m, "Metres per source unit (default: detected from the height)")
      ->check(number_above_at_most(0, 1e3));
  info_cmd->add_flag("--strict", info->strict, "More frames of data than 'Frames:' announces is an error");
  info_cmd->add_option("--position-channels", info->position_channels, kPositionChannelsHelp)
      ->check(CLI::IsMember({"auto", "absolute", "relative"}));
  info_cmd->add_flag("--json", info->json, "Print the report as JSON on stdout");

  auto skel = std::make_shared<SkeletonOptions>();
  CLI::App* skel_cmd = cmd->add_subcommand(
      "skeleton", "Write our skeleton file (joint names, parents, bind positions in metres) from MakeHuman's base mesh");
  skel_cmd->add_option("--makehuman", skel->makehuman, "MakeHuman base.obj (hm08, decimetres) with joint-* groups")
      ->required();
  skel_cmd->add_option("--out", skel->out, "Skeleton file to write (.json)")->required();

  return {cmd, [info, skel, info_cmd, skel_cmd, &global]() {
            if (info_cmd->parsed()) return run_motion_info(*info, global);
            if (skel_cmd->parsed()) return run_motion_skeleton(*skel, global);
            return 1;
          }};
}

Subcommand register_retarget(CLI::App& app, const GlobalOptions& global) {
  auto o = std::make_shared<RetargetCliOptions>();
  CLI::App* cmd = app.add_subcommand("retarget", "Retarget a BVH motion onto our skeleton and write it as a BVH");
  cmd->add_option("BVH", o->path, "Motion file (.bvh)")->required();
  cmd->add_option("--skeleton", o->skeleton, "Our skeleton file with bind positions (see tryon motion skeleton)")
      ->required();
  cmd->add_option("--out", o->out, "BVH file to write (our skeleton, metres, y up)")->required();
  cmd->add_option("--mapping", o->mapping_file, "JSON file overriding the automatic joint mapping");
  cmd->add_option("--up", o->up, "Source up axis: auto (default), y, z, -y, -z, x, -x");
  cmd->add_option("--units", o->unit_m, "Metres per source unit (default: detected; only used without legs)")
      ->check(number_above_at_most(0, 1e3));
  cmd->add_option("--root-scale", o->root_scale, "Scale of the root translation (default: leg-length ratio)")
      ->check(number_above_at_most(0, 1e6));
  cmd->add_option("--rest-alignment", o->rest_alignment,
                  "relative (default: the source's rest pose gives our bind pose) or absolute (our bones take the "
                  "source's bone directions)");
  cmd->add_option("--order", o->order, "Rotation channel order written, e.g. ZXY (default), XYZ");
  cmd->add_option("--decimals", o->decimals, "Digits after the decimal point in the output (default 6; -1: exact)")
      ->check(number_in(-1, 17));
  cmd->add_flag("--strict", o->strict, "More frames of data than 'Frames:' announces is an error");
  cmd->add_option("--position-channels", o->position_channels, kPositionChannelsHelp)
      ->check(CLI::IsMember({"auto", "absolute", "relative"}));
  cmd->add_flag("--json", o->json, "Print a JSON report (mapping, conventions, scale) on stdout");
  return {cmd, [o, &global]() { return run_retarget(*o, global); }};
}

}  // namespace tryon::app
