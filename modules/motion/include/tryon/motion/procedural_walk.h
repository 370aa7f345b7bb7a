#pragma once
// A generated walk on our skeleton: the motion the demo uses when no motion
// capture file is at hand (Debian's assimp-testmodels missing).
//
// Gait model (a textbook sinusoidal gait, not motion capture): with phase
// phi = 2 pi t / cycle, the left hip flexes by -A_hip sin(phi) about x
// (negative = thigh forward, towards +z), the right half a cycle later; each
// knee flexes by A_knee max(0, cos(phi)) while its foot swings forward, the
// ankles keep the sole roughly level, the arms hang at `arm_drop` from the
// T-pose and swing opposite to the legs, the elbows bend a little. The pelvis
// moves forward at a constant speed (stride length / half cycle) and is
// lowered each frame so that the lower ankle stays at its bind height (the
// stance foot does not sink into the floor or float above it).
//
// Frame: ours (metres, y up, faces +z, left is +x); the skeleton's bind pose
// must be the T-pose (arms along +-x), as the generated mannequin's is.
#include "tryon/motion/retarget.h"

namespace tryon::motion {

struct WalkOptions {
  double duration_s = 4.0;       ///< length of the clip, seconds; (0, 600]
  double fps = 30.0;             ///< frames per second; [1, 240]
  double cycle_s = 1.1;          ///< one gait cycle (two steps), seconds; [0.3, 5]
  double hip_amplitude_deg = 22.0;   ///< thigh swing either side of vertical; [0, 45]
  double knee_amplitude_deg = 45.0;  ///< peak knee flexion in swing; [0, 90]
  double arm_drop_deg = 72.0;        ///< arms lowered from the T-pose; [0, 85]
  double arm_swing_deg = 14.0;       ///< arm swing either side; [0, 45]
  double elbow_bend_deg = 12.0;      ///< constant elbow flexion; [0, 90]
};

/// Throws InvalidInput naming the first option outside its range.
void check_walk_options(const WalkOptions& options);

/// The walk on `skeleton` (@pre skeleton.has_positions, joints of the built-in
/// skeleton). Throws InvalidInput for options outside their ranges or a
/// skeleton that lacks a joint the gait drives. Deterministic.
RetargetedMotion generate_walk(const Skeleton& skeleton, const WalkOptions& options = {});

/// The number of frames generate_walk makes with these options.
int walk_frame_count(const WalkOptions& options);

}  // namespace tryon::motion
