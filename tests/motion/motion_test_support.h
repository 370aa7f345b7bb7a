#pragma once
// Shared by the motion tests: the five BVH files of the data README and small
// hand-written BVH texts.
#include "support/test_support.h"

#include "tryon/motion/bvh.h"
#include "tryon/motion/skeleton.h"

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace tryon::test {

struct BvhFixture {
  std::string label;
  std::filesystem::path path;
  int joints;          ///< JOINT + ROOT blocks
  int frames;          ///< frames kept (the `Frames:` count)
  int data_frames;     ///< frame lines in the file
  int channels;
  double frame_time;
};

/// The five files; those missing are skipped with a warning (a failure under CI=true).
inline std::vector<BvhFixture> bvh_fixtures() {
  std::vector<BvhFixture> out;
  auto shared = [&](const char* rel, const char* label, int frames) {
    if (const auto p = find_data(rel)) out.push_back({label, *p, 31, frames, frames, 96, 0.0083333});
  };
  shared("bvh/cmu_131_01.bvh", "cmu_131_01", 994);
  shared("bvh/cmu_131_02.bvh", "cmu_131_02", 1247);
  const std::filesystem::path assimp = "/usr/share/assimp/models/BVH";
  if (const auto p = find_system_file(assimp / "01_01.bvh", "assimp-testmodels"))
    out.push_back({"01_01", *p, 31, 2752, 2752, 96, 0.0083333});
  if (const auto p = find_system_file(assimp / "01_03.bvh", "assimp-testmodels"))
    out.push_back({"01_03", *p, 31, 4511, 4511, 96, 0.0083333});
  if (const auto p = find_system_file(assimp / "Boxing_Toes.bvh", "assimp-testmodels"))
    out.push_back({"Boxing_Toes", *p, 21, 3069, 3070, 66, 0.01});
  return out;
}

/// A small figure in BVH text: y up, facing +z, left +x, centimetres, T-pose,
/// CMU-style names; one rest frame and `extra_frames` more with the given rows
/// (each 3 + 3 * 17 values).
std::string stick_figure_bvh(const std::vector<std::vector<double>>& frames = {});

struct TreeJoint {
  std::string name;
  std::string parent;  ///< "" for the root; parents listed first
  double x = 0, y = 0, z = 0;  ///< OFFSET
};
/// A BVH text of this tree (root 6 channels, others Z X Y rotations; leaves get an
/// End Site 1 unit up), with one rest frame.
std::string tree_bvh(const std::vector<TreeJoint>& joints);

/// A hand-built T-pose mannequin of our skeleton (metres, y up, facing +z).
motion::Skeleton tpose_mannequin();

/// `m` with its first frame kept, then at its rest pose (every rotation 0, every
/// position channel its OFFSET component): frame 0 exactly, frame 1 with the root
/// turned by `root_rotation_deg` (Z X Y, degrees) and moved by `root_shift`.
/// @pre the root's channels are Xposition Yposition Zposition and three rotations.
motion::BvhMotion rest_pose_motion(const motion::BvhMotion& m, const Eigen::Vector3d& root_rotation_deg,
                                   const Eigen::Vector3d& root_shift);

/// `m` with its axes changed by R: offsets, End Sites and the root's position
/// channels rotated (the other channels kept, so rotations must be about axes R keeps).
motion::BvhMotion rotate_axes(const motion::BvhMotion& m, const Eigen::Matrix3d& R);

}  // namespace tryon::test
