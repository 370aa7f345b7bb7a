#pragma once
// Is this garment worn on this body, in the same units? A garment in
// centimetres against a body in metres lies far outside it and is "clean"
// with 98 m of clearance: a wrong verdict from a user mistake. These checks
// refuse such pairs before any proof is attempted.
//
// Sizes are the diagonals of the axis-aligned bounding boxes. A garment is
// refused when
//   - its size is outside [kMinGarmentSizeRatio, kMaxGarmentSizeRatio] times
//     the body's. Worn garments measure 0.1 (a glove, a hat) to 1.5 times
//     their body; mm, cm, dm and inches against metres are factors of 1000,
//     100, 10 and 39. So a garment in a larger unit than its body (cm on m)
//     is always refused, and one in a smaller unit whenever it comes out
//     below a twentieth (a shirt in metres on a body in decimetres: 0.04);
//     a long garment on a body in decimetres (0.08) is the case left to the
//     other two tests and to the body-height warning of the commands;
//   - its box does not meet the body's box grown by a quarter of the body's
//     size on every side (placed elsewhere, or another origin);
//   - the median distance from its vertices (a deterministic sample of at
//     most 256) to the nearest body vertex (of at most 4096, every k-th) is
//     more than kMaxMedianDistanceRatio times the body's size: it does not
//     sit on the body.
#include "tryon/core/mesh.h"

#include <optional>
#include <string>

namespace tryon::verify {

inline constexpr double kMinGarmentSizeRatio = 0.05;
inline constexpr double kMaxGarmentSizeRatio = 3.0;
inline constexpr double kMaxMedianDistanceRatio = 0.3;

/// The size test (one pass over the vertices): the reason in words, or
/// nullopt. SequenceVerifier applies it to every frame, so no frame of a
/// garment in other units is ever clean. @pre finite coordinates
std::optional<std::string> garment_scale_problem(const MatrixX3dR& V_body, const MatrixX3dR& V_garment);

/// The box and distance tests (a few milliseconds on a 13k-vertex body),
/// for the inputs of a command: a garment far from the body is a legal
/// geometric question but not a try-on.
std::optional<std::string> garment_placement_problem(const MatrixX3dR& V_body, const MatrixX3dR& V_garment);

/// All three tests; InvalidInput "<garment>: ... <body> ..." with the sizes
/// and what to check (--scale, --body-scale, --garment-scale).
void check_garment_on_body(const MatrixX3dR& V_body, const MatrixX3dR& V_garment, const std::string& body_name,
                           const std::string& garment_name);

}  // namespace tryon::verify
