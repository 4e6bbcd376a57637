#include "preview/uv_preview.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

namespace unfold {
namespace {

constexpr int kMaxSize = 16384;
constexpr std::size_t kCheckEvery = 4096;  //!< triangles between run.check() calls

Rgba from_hsv(double h, double s, double v) {
  const double c = v * s;
  const double hp = h * 6.0;
  const double x = c * (1.0 - std::abs(std::fmod(hp, 2.0) - 1.0));
  double r = 0, g = 0, b = 0;
  if (hp < 1)
    r = c, g = x;
  else if (hp < 2)
    r = x, g = c;
  else if (hp < 3)
    g = c, b = x;
  else if (hp < 4)
    g = x, b = c;
  else if (hp < 5)
    r = x, b = c;
  else
    r = c, b = x;
  const double m = v - c;
  const auto byte = [m](double value) { return static_cast<std::uint8_t>(std::lround((value + m) * 255.0)); };
  return Rgba{byte(r), byte(g), byte(b), 255};
}

double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& p) {
  return (b.x() - a.x()) * (p.y() - a.y()) - (b.y() - a.y()) * (p.x() - a.x());
}

//! Fills the pixels whose centres lie in the triangle (pixel coordinates), either orientation.
void fill_triangle(Image& image, const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                   Rgba colour) {
  const double area = cross(a, b, c);
  if (area == 0.0 || !std::isfinite(area)) return;
  const double sign = area > 0 ? 1.0 : -1.0;
  const int x0 = std::max(0, static_cast<int>(std::floor(std::min({a.x(), b.x(), c.x()}))));
  const int x1 = std::min(image.width - 1, static_cast<int>(std::ceil(std::max({a.x(), b.x(), c.x()}))));
  const int y0 = std::max(0, static_cast<int>(std::floor(std::min({a.y(), b.y(), c.y()}))));
  const int y1 = std::min(image.height - 1, static_cast<int>(std::ceil(std::max({a.y(), b.y(), c.y()}))));
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      const Eigen::Vector2d p(x + 0.5, y + 0.5);
      if (sign * cross(a, b, p) >= 0 && sign * cross(b, c, p) >= 0 && sign * cross(c, a, p) >= 0)
        image.set(x, y, colour);
    }
}

//! A 1 px line by uniform steps along its longer axis (clipped to the image).
void draw_line(Image& image, const Eigen::Vector2d& a, const Eigen::Vector2d& b, Rgba colour) {
  const Eigen::Vector2d d = b - a;
  const double length = std::max(std::abs(d.x()), std::abs(d.y()));
  if (!std::isfinite(length)) return;
  const int steps = std::max(1, static_cast<int>(std::ceil(std::min(length, 4.0 * kMaxSize))));
  for (int i = 0; i <= steps; ++i) {
    const Eigen::Vector2d p = a + d * (static_cast<double>(i) / steps);
    const int x = static_cast<int>(std::floor(p.x()));
    const int y = static_cast<int>(std::floor(p.y()));
    if (x >= 0 && y >= 0 && x < image.width && y < image.height) image.set(x, y, colour);
  }
}

using UvKey = std::pair<double, double>;
using EdgeKey = std::tuple<std::uint32_t, UvKey, UvKey>;  //!< chart, then the endpoints' UVs in order

//! Edges of each chart that no other triangle of the chart shares (same UVs, either direction).
std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> boundary_edges(const PreviewLayout& layout) {
  std::map<EdgeKey, int> count;
  const std::size_t n = layout.chart.size();
  for (std::size_t t = 0; t < n; ++t)
    for (int c = 0; c < 3; ++c) {
      const Eigen::Vector2d& p = layout.corner_uv[3 * t + c];
      const Eigen::Vector2d& q = layout.corner_uv[3 * t + (c + 1) % 3];
      UvKey a{p.x(), p.y()}, b{q.x(), q.y()};
      if (b < a) std::swap(a, b);
      ++count[{layout.chart[t], a, b}];
    }
  std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> out;
  for (const auto& [key, uses] : count)
    if (uses == 1) {
      const auto& [chart, a, b] = key;
      out.emplace_back(Eigen::Vector2d(a.first, a.second), Eigen::Vector2d(b.first, b.second));
    }
  return out;
}

}  // namespace

Rgba Image::at(int x, int y) const {
  const std::size_t i = (static_cast<std::size_t>(y) * width + x) * 4;
  return Rgba{rgba[i], rgba[i + 1], rgba[i + 2], rgba[i + 3]};
}

void Image::set(int x, int y, Rgba colour) {
  const std::size_t i = (static_cast<std::size_t>(y) * width + x) * 4;
  rgba[i] = colour.r;
  rgba[i + 1] = colour.g;
  rgba[i + 2] = colour.b;
  rgba[i + 3] = colour.a;
}

Rgba chart_colour(std::uint32_t chart) {
  constexpr double kGolden = 0.6180339887498949;
  const double hue = std::fmod(0.07 + kGolden * static_cast<double>(chart), 1.0);
  const double saturation = 0.50 + 0.15 * static_cast<double>(chart % 3);
  const double value = 0.70 + 0.10 * static_cast<double>((chart / 3) % 3);
  return from_hsv(hue, saturation, value);
}

Result<Image> draw_uv_preview(const PreviewLayout& layout, const PreviewOptions& options, RunContext& run) {
  if (options.size < 1 || options.size > kMaxSize)
    return fail(Errc::invalid_argument, "preview size must be in [1, 16384]");
  if (layout.corner_uv.size() != 3 * layout.chart.size())
    return fail(Errc::invalid_argument, "the layout needs 3 UVs per triangle");
  Image image;
  image.width = image.height = options.size;
  image.rgba.resize(static_cast<std::size_t>(options.size) * options.size * 4);
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) image.set(x, y, options.background);
  const double scale = options.size;
  for (std::size_t t = 0; t < layout.chart.size(); ++t) {
    if (t % kCheckEvery == 0) UNFOLD_RETURN_IF_ERROR(run.check());
    fill_triangle(image, layout.corner_uv[3 * t] * scale, layout.corner_uv[3 * t + 1] * scale,
                  layout.corner_uv[3 * t + 2] * scale, chart_colour(layout.chart[t]));
  }
  if (options.outline.a == 0) return image;
  UNFOLD_RETURN_IF_ERROR(run.check());
  for (const auto& [a, b] : boundary_edges(layout)) draw_line(image, a * scale, b * scale, options.outline);
  return image;
}

}  // namespace unfold
