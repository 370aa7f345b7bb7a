#pragma once
// Biovision Hierarchy (BVH) motion files: our own reader and writer.
//
// Grammar read: `HIERARCHY`, one `ROOT name { ... }`, nested `JOINT name { ... }`
// and `End Site { OFFSET x y z }` blocks, `OFFSET x y z`, `CHANNELS n c1 ... cn`
// with any subset (0 to 6, each at most once) of Xposition Yposition Zposition
// Xrotation Yrotation Zrotation in any order, on any joint (position channels on
// non-root joints too); then `MOTION`, `Frames: N`, `Frame Time: t` and N lines
// of numbers, one line per frame, one number per channel in hierarchy order.
// Keywords and channel names are case-insensitive; spaces, tabs, CR/LF and
// CRLF line ends, blank lines and trailing blank lines are accepted. A joint
// name is the rest of its line (names with spaces, as in "Bip01 L Thigh", work);
// a `{` may end that line. Names must be unique.
//
// Errors are InvalidInput naming "file:line" and what was expected: a second
// ROOT (one skeleton per file), a missing or extra brace, an unknown or repeated
// channel, a CHANNELS count that does not match its list, a frame with too few
// or too many values, a value that is not a finite number, a frame time that is
// not > 0, a `Frames:` count that does not match the data (or above 0 when the
// hierarchy has no channel at all), a NUL byte.
//
// Frame count: fewer frames of data than `Frames:` announces is always an error.
// More complete frames than announced is an error with strict_frame_count; by
// default the announced frames are kept and the extra ones reported in
// BvhReadInfo::warnings (assimp's Boxing_Toes.bvh announces 3069 and has 3070,
// as some exporters write N+1; assimp's own reader also keeps N). The extra lines
// must still be valid frames.
//
// Position channels on non-root joints are read one of two ways (PositionChannels):
// absolute, each value replacing that OFFSET component (the common reading:
// Blender, three.js), or relative, each value added to OFFSET (MakeHuman's pose
// files, which write 0 on every joint's position channels and whose own loader
// ignores them). By default the reader picks, per file, the reading under which the
// joints stay nearer their rest translation over all frames (a bone keeps its
// length, so the right reading moves the joints least; see detect_position_channels):
// a file whose values are near its OFFSETs reads as absolute, one whose values are
// near 0 as relative. The root's position channels are always absolute.
//
// Units and axes are whatever the file uses (see conventions.h to detect them).
#include <Eigen/Core>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace tryon::motion {

enum class Channel : std::uint8_t { Xposition, Yposition, Zposition, Xrotation, Yrotation, Zrotation };

/// "Xposition", ..., "Zrotation".
const char* to_string(Channel c);
inline bool is_rotation(Channel c) { return c >= Channel::Xrotation; }
/// 0, 1, 2 for X, Y, Z.
inline int axis_of(Channel c) { return static_cast<int>(c) % 3; }

struct BvhJoint {
  std::string name;
  int parent = -1;  ///< index into BvhMotion::joints; -1 for the root (joint 0)
  /// OFFSET: the joint's position in its parent's frame at the rest pose, file units.
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  /// CHANNELS in file order.
  std::vector<Channel> channels;
  /// Column of channels[0] in a frame row (channels are numbered in hierarchy order).
  int first_channel = 0;
  bool has_end_site = false;
  /// The End Site's OFFSET (file units, in this joint's frame); meaningful if has_end_site.
  Eigen::Vector3d end_site = Eigen::Vector3d::Zero();
};

/// What a non-root joint's position channels hold (see the top of this file).
enum class PositionChannels { Absolute, Relative };
/// "absolute" / "relative".
const char* to_string(PositionChannels p);
/// "absolute" / "relative"; InvalidInput otherwise.
PositionChannels parse_position_channels(const std::string& text);

/// A parsed BVH file: the hierarchy (joints in file order, parents before
/// children) and the frames (row-major, #frames by #channels, values as in the
/// file: positions in file units, rotations in degrees).
struct BvhMotion {
  std::vector<BvhJoint> joints;
  int num_channels = 0;
  int num_frames = 0;
  double frame_time = 0.0;  ///< seconds per frame, > 0
  std::vector<double> values;  ///< num_frames * num_channels
  /// How non-root joints' position channels are read (forward kinematics).
  PositionChannels non_root_positions = PositionChannels::Absolute;

  double value(int frame, int column) const { return values[static_cast<std::size_t>(frame) * num_channels + column]; }
  double& value(int frame, int column) { return values[static_cast<std::size_t>(frame) * num_channels + column]; }
  double frames_per_second() const { return 1.0 / frame_time; }
  double duration_seconds() const { return num_frames * frame_time; }
  /// Index of the joint with this name, -1 if none.
  int find_joint(std::string_view name) const;
  /// Indices of the children of joint j, in file order. O(#joints).
  std::vector<int> children(int j) const;
};

struct BvhReadOptions {
  /// More frames of data than `Frames:` announces is an error (default: kept out, with a warning).
  bool strict_frame_count = false;
  /// How to read non-root position channels; empty (default): detected.
  std::optional<PositionChannels> non_root_positions;
};

/// What the reader tolerated.
struct BvhReadInfo {
  int extra_frames_ignored = 0;  ///< complete frames after the announced count
  std::vector<std::string> warnings;  ///< "name:line: ..." messages
  /// Non-root joints with position channels, and whether their reading was
  /// detected (false without such joints, or when the options gave it).
  int non_root_joints_with_positions = 0;
  bool non_root_positions_detected = false;
};

/// The reading of non-root position channels that keeps the joints nearest their
/// rest translation: over every frame and every position channel c of a non-root
/// joint with OFFSET component o, absolute costs |value - o| and relative |value|;
/// relative only if its total is smaller (so a file without such channels, or
/// whose OFFSET components on them are 0, reads as absolute).
PositionChannels detect_position_channels(const BvhMotion& motion);

/// Joints below the root with at least one position channel (those whose
/// reading non_root_positions decides).
int count_non_root_joints_with_positions(const BvhMotion& motion);

/// Parses BVH text; `name` is used in error messages ("name:line: ...").
BvhMotion parse_bvh(std::string_view text, const std::string& name, const BvhReadOptions& options = {},
                    BvhReadInfo* info = nullptr);

/// Reads a BVH file (IoError if it cannot be read, InvalidInput if malformed).
BvhMotion read_bvh(const std::filesystem::path& path, const BvhReadOptions& options = {},
                   BvhReadInfo* info = nullptr);

struct BvhWriteOptions {
  /// Digits after the decimal point for frame values and offsets; -1 (default)
  /// writes the shortest decimal that reads back to the same double (exact round trip).
  int decimals = -1;
};

/// Checks that `motion` is consistent (unique non-empty names, parents before
/// children, one root, channel columns in hierarchy order, #values, frame time > 0,
/// finite numbers); throws InvalidInput naming the first problem.
void check_bvh(const BvhMotion& motion);

/// The BVH text of `motion` (tabs for indentation, LF line ends). Reading it back
/// gives the same hierarchy and the same values (exactly with decimals = -1, to
/// the printed precision otherwise). @pre check_bvh(motion) passes (checked).
std::string bvh_to_string(const BvhMotion& motion, const BvhWriteOptions& options = {});

/// Writes `motion` atomically (temporary file, then rename): nothing is written on error.
void write_bvh(const std::filesystem::path& path, const BvhMotion& motion, const BvhWriteOptions& options = {});

}  // namespace tryon::motion
