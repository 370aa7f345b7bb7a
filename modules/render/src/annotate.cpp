#include "tryon/render/annotate.h"

#include "tryon/core/errors.h"

#include <algorithm>
#include <cctype>
#include <cmath>

namespace tryon::render {

namespace {

constexpr double kPi = 3.14159265358979323846;

// 5 x 7 glyphs, one row per entry, the leftmost column in bit 4 (the
// classic HD44780 character shapes).
struct Glyph {
  char c;
  std::uint8_t rows[7];
};

constexpr Glyph kGlyphs[] = {
    {'0', {0x0E, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0E}}, {'1', {0x04, 0x0C, 0x04, 0x04, 0x04, 0x04, 0x0E}},
    {'2', {0x0E, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1F}}, {'3', {0x1F, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0E}},
    {'4', {0x02, 0x06, 0x0A, 0x12, 0x1F, 0x02, 0x02}}, {'5', {0x1F, 0x10, 0x1E, 0x01, 0x01, 0x11, 0x0E}},
    {'6', {0x06, 0x08, 0x10, 0x1E, 0x11, 0x11, 0x0E}}, {'7', {0x1F, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08}},
    {'8', {0x0E, 0x11, 0x11, 0x0E, 0x11, 0x11, 0x0E}}, {'9', {0x0E, 0x11, 0x11, 0x0F, 0x01, 0x02, 0x0C}},
    {'a', {0x0E, 0x11, 0x11, 0x11, 0x1F, 0x11, 0x11}}, {'b', {0x1E, 0x11, 0x11, 0x1E, 0x11, 0x11, 0x1E}},
    {'c', {0x0E, 0x11, 0x10, 0x10, 0x10, 0x11, 0x0E}}, {'d', {0x1C, 0x12, 0x11, 0x11, 0x11, 0x12, 0x1C}},
    {'e', {0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x1F}}, {'f', {0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x10}},
    {'g', {0x0E, 0x11, 0x10, 0x17, 0x11, 0x11, 0x0F}}, {'h', {0x11, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11}},
    {'i', {0x0E, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0E}}, {'j', {0x07, 0x02, 0x02, 0x02, 0x02, 0x12, 0x0C}},
    {'k', {0x11, 0x12, 0x14, 0x18, 0x14, 0x12, 0x11}}, {'l', {0x10, 0x10, 0x10, 0x10, 0x10, 0x10, 0x1F}},
    {'m', {0x11, 0x1B, 0x15, 0x15, 0x11, 0x11, 0x11}}, {'n', {0x11, 0x11, 0x19, 0x15, 0x13, 0x11, 0x11}},
    {'o', {0x0E, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E}}, {'p', {0x1E, 0x11, 0x11, 0x1E, 0x10, 0x10, 0x10}},
    {'q', {0x0E, 0x11, 0x11, 0x11, 0x15, 0x12, 0x0D}}, {'r', {0x1E, 0x11, 0x11, 0x1E, 0x14, 0x12, 0x11}},
    {'s', {0x0F, 0x10, 0x10, 0x0E, 0x01, 0x01, 0x1E}}, {'t', {0x1F, 0x04, 0x04, 0x04, 0x04, 0x04, 0x04}},
    {'u', {0x11, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E}}, {'v', {0x11, 0x11, 0x11, 0x11, 0x11, 0x0A, 0x04}},
    {'w', {0x11, 0x11, 0x11, 0x15, 0x15, 0x15, 0x0A}}, {'x', {0x11, 0x11, 0x0A, 0x04, 0x0A, 0x11, 0x11}},
    {'y', {0x11, 0x11, 0x11, 0x0A, 0x04, 0x04, 0x04}}, {'z', {0x1F, 0x01, 0x02, 0x04, 0x08, 0x10, 0x1F}},
    {' ', {0, 0, 0, 0, 0, 0, 0}},                      {'.', {0, 0, 0, 0, 0, 0x0C, 0x0C}},
    {':', {0, 0x0C, 0x0C, 0, 0x0C, 0x0C, 0}},          {'-', {0, 0, 0, 0x1F, 0, 0, 0}},
    {'/', {0, 0x01, 0x02, 0x04, 0x08, 0x10, 0}},       {'%', {0x18, 0x19, 0x02, 0x04, 0x08, 0x13, 0x03}},
    {'(', {0x02, 0x04, 0x08, 0x08, 0x08, 0x04, 0x02}}, {')', {0x08, 0x04, 0x02, 0x02, 0x02, 0x04, 0x08}},
    {'+', {0, 0x04, 0x04, 0x1F, 0x04, 0x04, 0}},
};
constexpr Glyph kUnknown = {'?', {0x1F, 0x11, 0x11, 0x11, 0x11, 0x11, 0x1F}};

const Glyph& glyph(char c) {
  const char lower = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  for (const Glyph& g : kGlyphs)
    if (g.c == lower) return g;
  return kUnknown;
}

void put(Image& image, int x, int y, Rgb colour) {
  if (x < 0 || y < 0 || x >= image.width || y >= image.height) return;
  std::uint8_t* p = image.pixel(x, y);
  p[0] = colour[0], p[1] = colour[1], p[2] = colour[2];
}

constexpr int kCellWidth = 6, kCellHeight = 9;  // a glyph, one column of space and a one-row margin above and below

}  // namespace

std::optional<Eigen::Vector2d> project_to_pixel(const Camera& camera, int width, int height,
                                                const Eigen::Vector3d& point) {
  if (width <= 0 || height <= 0) throw InvalidInput("project_to_pixel: the picture has no pixels");
  if (!point.allFinite()) return std::nullopt;
  // The renderer's basis: w from the target to the eye, r right, u up (the
  // renderer refuses these cameras too).
  if (!((camera.eye - camera.target).norm() > 0)) throw InvalidInput("project_to_pixel: eye and target coincide");
  const Eigen::Vector3d w = (camera.eye - camera.target).normalized();
  if (!(camera.up.cross(w).norm() > 1e-12 * camera.up.norm()))
    throw InvalidInput("project_to_pixel: up is parallel to the view direction");
  const Eigen::Vector3d r = camera.up.cross(w).normalized();
  const Eigen::Vector3d u = w.cross(r);
  const Eigen::Vector3d d = point - camera.eye;
  const double aspect = static_cast<double>(width) / height;
  double px = 0, py = 0;
  if (camera.projection == Projection::Perspective) {
    const double depth = -d.dot(w);
    if (!(depth > 0)) return std::nullopt;
    const double half_h = std::tan(0.5 * camera.vertical_fov_degrees * kPi / 180), half_w = half_h * aspect;
    px = d.dot(r) / (depth * half_w);
    py = d.dot(u) / (depth * half_h);
  } else {
    const double half_h = 0.5 * camera.ortho_height, half_w = half_h * aspect;
    px = d.dot(r) / half_w;
    py = d.dot(u) / half_h;
  }
  // The renderer's image plane: px = 2 x / width - 1, py = 1 - 2 y / height.
  return Eigen::Vector2d(0.5 * (px + 1) * width, 0.5 * (1 - py) * height);
}

void draw_ring(Image& image, const Eigen::Vector2d& centre, double radius, double thickness, Rgb colour) {
  const Rgb white = {255, 255, 255};
  const double outer = radius + 1, inner = radius - thickness - 1;
  // Nothing to draw (and no out-of-range integers) when the ring misses the picture.
  if (!centre.allFinite() || !std::isfinite(outer) || centre.x() + outer < 0 || centre.y() + outer < 0 ||
      centre.x() - outer > image.width || centre.y() - outer > image.height)
    return;
  const int x0 = static_cast<int>(std::floor(centre.x() - outer)), x1 = static_cast<int>(std::ceil(centre.x() + outer));
  const int y0 = static_cast<int>(std::floor(centre.y() - outer)), y1 = static_cast<int>(std::ceil(centre.y() + outer));
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      const double d = std::hypot(x + 0.5 - centre.x(), y + 0.5 - centre.y());
      if (d <= radius && d >= radius - thickness)
        put(image, x, y, colour);
      else if (d <= outer && d >= inner)
        put(image, x, y, white);
    }
}

std::array<int, 2> label_size(const std::string& text, int scale) {
  const int s = std::max(1, scale);
  return {(kCellWidth * static_cast<int>(text.size()) + 1) * s, kCellHeight * s};
}

int draw_label(Image& image, int x, int y, const std::string& text, int scale, Rgb colour, Rgb background) {
  const int s = std::max(1, scale);
  const auto [w, h] = label_size(text, s);
  for (int yy = 0; yy < h; ++yy)
    for (int xx = 0; xx < w; ++xx) put(image, x + xx, y + yy, background);
  for (std::size_t i = 0; i < text.size(); ++i) {
    const Glyph& g = glyph(text[i]);
    const int gx = x + (1 + kCellWidth * static_cast<int>(i)) * s, gy = y + s;
    for (int row = 0; row < 7; ++row)
      for (int col = 0; col < 5; ++col)
        if (g.rows[row] & (0x10 >> col))
          for (int dy = 0; dy < s; ++dy)
            for (int dx = 0; dx < s; ++dx) put(image, gx + col * s + dx, gy + row * s + dy, colour);
  }
  return w;
}

}  // namespace tryon::render
