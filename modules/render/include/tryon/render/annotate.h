#pragma once
// Marks drawn on rendered pictures (issue 22): where a 3D point lands in a
// picture, a ring around it, and a short label ("frame 387") in a fixed
// 5 x 7 pixel font, so that an overview shows where its close-up is and a
// video frame says which frame it is. Deterministic, no font files.
#include "tryon/render/image.h"
#include "tryon/render/renderer.h"

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <optional>
#include <string>

namespace tryon::render {

using Rgb = std::array<std::uint8_t, 3>;

/// The pixel coordinates (x right, y down, pixel centres at +0.5) where
/// `point` appears in a width x height picture of `camera`, as the renderer
/// casts its rays; nullopt behind a perspective camera.
std::optional<Eigen::Vector2d> project_to_pixel(const Camera& camera, int width, int height,
                                                const Eigen::Vector3d& point);

/// A ring of `radius` pixels (outer edge) and `thickness` pixels around
/// (cx, cy), clipped to the picture, with a one-pixel white halo inside and
/// out so that it reads on red and dark surfaces alike.
void draw_ring(Image& image, const Eigen::Vector2d& centre, double radius, double thickness, Rgb colour);

/// `text` (digits, letters a-z and A-Z as lower case, space . : - / % ( ) +)
/// with its top-left corner at (x, y), each glyph 5 x 7 pixels times `scale`
/// on a 6 x 9 cell, on a filled box of `background`; clipped to the picture.
/// Other characters are drawn as a hollow box. Returns the width drawn.
int draw_label(Image& image, int x, int y, const std::string& text, int scale, Rgb colour, Rgb background);

/// The width and height draw_label takes for `text` at `scale`.
std::array<int, 2> label_size(const std::string& text, int scale);

}  // namespace tryon::render
