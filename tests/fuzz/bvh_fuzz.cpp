// libFuzzer target for the BVH reader (built with clang-14, -fsanitize=fuzzer,address,undefined
// by tests/fuzz/CMakeLists.txt). Properties checked on every input:
//  - the reader either returns a motion or throws InvalidInput naming the input ("fuzz.bvh...");
//    anything else (another exception, a sanitizer report, a crash, a hang) is a finding;
//  - whatever it reads, the writer writes and the reader reads back to the same motion;
//  - forward kinematics of the first frames runs and gives unit quaternions.
#include "tryon/core/errors.h"
#include "tryon/motion/bvh.h"
#include "tryon/motion/kinematics.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

namespace {

[[noreturn]] void finding(const char* what) {
  std::fprintf(stderr, "bvh_fuzz: %s\n", what);
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace tryon::motion;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  BvhMotion m;
  try {
    m = parse_bvh(text, "fuzz.bvh");
  } catch (const tryon::InvalidInput& e) {
    if (std::string_view(e.what()).substr(0, 8) != "fuzz.bvh") finding("error message does not name the input");
    return 0;
  }
  try {
    check_bvh(m);
  } catch (const tryon::InvalidInput& e) {
    std::fprintf(stderr, "%s\n", e.what());
    finding("the reader returned a motion that check_bvh rejects");
  }
  const std::string written = bvh_to_string(m);
  const BvhMotion again = parse_bvh(written, "again.bvh");
  if (again.joints.size() != m.joints.size() || again.values != m.values || again.num_frames != m.num_frames ||
      again.frame_time != m.frame_time)
    finding("write then read changed the motion");
  for (std::size_t j = 0; j < m.joints.size(); ++j)
    if (again.joints[j].name != m.joints[j].name || again.joints[j].parent != m.joints[j].parent ||
        again.joints[j].offset != m.joints[j].offset || again.joints[j].channels != m.joints[j].channels)
      finding("write then read changed the hierarchy");
  // Kinematics on at most 4 frames (the values can be anything finite).
  BvhMotion head = m;
  head.num_frames = std::min(head.num_frames, 4);
  head.values.resize(static_cast<std::size_t>(head.num_frames) * head.num_channels);
  const JointTrajectories fk = forward_kinematics(head);
  for (const auto& q : fk.q_world)
    if (!(std::abs(q.norm() - 1.0) < 1e-9)) finding("forward kinematics gave a non-unit quaternion");
  return 0;
}
