#include "pack/pack.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "pack/min_area_box.h"
#include "pack/raster_pack.h"
#include "pack/skyline.h"

namespace unfold {
namespace {

//! Bisection stops when the feasible and infeasible scales are this close (relative).
constexpr double kScaleTolerance = 1e-4;
constexpr int kMaxSearchSteps = 40;

//! A chart turned onto its minimum-area box: the rotation, and the box in rotated chart units.
struct OrientedBox {
  double rotation = 0.0;
  Eigen::Vector2d lo = Eigen::Vector2d::Zero();    //!< lower-left corner of the rotated points
  Eigen::Vector2d size = Eigen::Vector2d::Zero();  //!< width >= height
};

OrientedBox orient(const PackChart& chart) {
  OrientedBox box;
  if (chart.points.empty()) return box;
  box.rotation = min_area_rotation(chart.points);
  const Placement turn{box.rotation, Eigen::Vector2d::Zero()};
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(INFINITY), hi = Eigen::Vector2d::Constant(-INFINITY);
  for (const Eigen::Vector2d& p : chart.points) {  // the same arithmetic as the final placement
    const Eigen::Vector2d q = turn.apply(p, 1.0);
    lo = lo.cwiseMin(q), hi = hi.cwiseMax(q);
  }
  box.lo = lo;
  box.size = hi - lo;
  return box;
}

Status check_input(const std::vector<PackChart>& charts, const PackOptions& options) {
  if (options.padding < 0) return fail(Errc::invalid_argument, "pack: padding must be >= 0", "/padding");
  if (options.resolution <= 2 * options.padding + 1)
    return fail(Errc::invalid_argument, "pack: resolution must exceed 2 * padding + 1", "/resolution");
  for (const PackChart& c : charts)
    for (const Eigen::Vector2d& p : c.points)
      if (!p.allFinite()) return fail(Errc::invalid_argument, "pack: a chart has non-finite UVs");
  return {};
}

//! The packing problem at one scale: boxes (padded by the gap on their right and top) in a square bin.
struct Problem {
  std::vector<OrientedBox> boxes;
  std::vector<std::size_t> order;  //!< tallest first, ties by index
  double gap = 0.0;                //!< (padding + 1) texels in UV units, between boxes and from the border
  double bin = 0.0;                //!< side of the bin: the unit square minus the borders, plus one gap

  std::vector<Eigen::Vector2d> padded(double scale) const {
    std::vector<Eigen::Vector2d> out(boxes.size());
    for (std::size_t i = 0; i < boxes.size(); ++i)
      out[i] = scale * boxes[i].size + Eigen::Vector2d::Constant(gap);
    return out;
  }
};

//! The largest scale the area and the widest/tallest box allow: no packing can do better.
double scale_upper_bound(const Problem& p) {
  double a = 0.0, b = 0.0, wmax = 0.0, hmax = 0.0;
  for (const OrientedBox& box : p.boxes) {
    a += box.size.x() * box.size.y();
    b += p.gap * (box.size.x() + box.size.y());
    wmax = std::max(wmax, box.size.x()), hmax = std::max(hmax, box.size.y());
  }
  const double c = static_cast<double>(p.boxes.size()) * p.gap * p.gap - p.bin * p.bin;  // < 0 here
  // The positive root of a s^2 + b s + c = 0, in the form that stays accurate when a is tiny (thin charts).
  const double root = std::sqrt(b * b - 4 * a * c);
  double bound = b + root > 0.0 ? -2 * c / (b + root) : INFINITY;
  if (wmax > 0.0) bound = std::min(bound, (p.bin - p.gap) / wmax);
  if (hmax > 0.0) bound = std::min(bound, (p.bin - p.gap) / hmax);
  return std::isfinite(bound) ? bound : 1.0;  // every chart is a point: any scale fits
}

using Corners = std::vector<Eigen::Vector2d>;

Result<std::optional<Corners>> try_scale(const Problem& p, double scale, const RunContext& run) {
  return skyline_pack(p.padded(scale), p.order, p.bin, p.bin, run);
}

PackResult finish(const Problem& p, double scale, const Corners& corners) {
  PackResult out;
  out.scale = scale;
  out.placements.resize(p.boxes.size());
  for (std::size_t i = 0; i < p.boxes.size(); ++i) {
    const OrientedBox& box = p.boxes[i];
    const Eigen::Vector2d corner = corners[i] + Eigen::Vector2d::Constant(p.gap);  // past the border
    out.placements[i] = Placement{box.rotation, corner - scale * box.lo};
    out.efficiency += scale * scale * box.size.x() * box.size.y();
  }
  return out;
}

}  // namespace

Eigen::Vector2d Placement::apply(const Eigen::Vector2d& uv, double scale) const {
  const double c = std::cos(rotation), s = std::sin(rotation);
  const Eigen::Vector2d turned(c * uv.x() - s * uv.y(), s * uv.x() + c * uv.y());
  return scale * shrink * turned + translation;
}

Result<PackResult> pack_boxes(const std::vector<PackChart>& charts, const PackOptions& options, RunContext& run) {
  UNFOLD_RETURN_IF_ERROR(check_input(charts, options));
  if (charts.empty()) return PackResult{};

  Problem p;
  p.gap = (options.padding + 1.0) / options.resolution;
  p.bin = 1.0 - p.gap;  // 1 - 2 gaps of border, plus the gap every padded box carries on its right/top
  p.boxes.reserve(charts.size());
  for (std::size_t i = 0; i < charts.size(); ++i) {
    if (i % 1024 == 0) UNFOLD_RETURN_IF_ERROR(run.check());
    p.boxes.push_back(orient(charts[i]));
  }
  p.order.resize(charts.size());
  std::iota(p.order.begin(), p.order.end(), std::size_t{0});
  std::stable_sort(p.order.begin(), p.order.end(), [&](std::size_t a, std::size_t b) {
    return p.boxes[a].size.y() > p.boxes[b].size.y();
  });

  const double cells = std::floor(p.bin / p.gap);
  if (static_cast<double>(charts.size()) > cells * cells)
    return fail(Errc::unprocessable, "pack: " + std::to_string(charts.size()) + " charts cannot fit in a " +
                                         std::to_string(options.resolution) + "^2 atlas with padding " +
                                         std::to_string(options.padding) + " even at zero size");

  double hi = scale_upper_bound(p);
  auto at_hi = try_scale(p, hi, run);
  if (!at_hi) return std::unexpected(at_hi.error());
  if (*at_hi) return finish(p, hi, **at_hi);

  auto at_zero = try_scale(p, 0.0, run);
  if (!at_zero) return std::unexpected(at_zero.error());
  if (!*at_zero)
    return fail(Errc::unprocessable, "pack: " + std::to_string(charts.size()) +
                                         " charts do not fit in the atlas even at zero size (too many charts "
                                         "for the resolution and padding)");
  double lo = 0.0;
  Corners best = std::move(**at_zero);
  for (int step = 0; step < kMaxSearchSteps && hi - lo > kScaleTolerance * hi; ++step) {
    run.progress("pack", static_cast<double>(step) / kMaxSearchSteps);
    const double mid = 0.5 * (lo + hi);
    auto attempt = try_scale(p, mid, run);
    if (!attempt) return std::unexpected(attempt.error());
    if (*attempt) lo = mid, best = std::move(**attempt);
    else hi = mid;
  }
  if (!(lo > 0.0))
    return fail(Errc::unprocessable, "pack: " + std::to_string(charts.size()) +
                                         " charts fit in the atlas only at zero size (too many charts for the "
                                         "resolution and padding)");
  return finish(p, lo, best);
}

namespace {

bool rasterizable(const std::vector<PackChart>& charts) {
  if (charts.empty() || charts.size() > kMaxRasterCharts) return false;
  return std::all_of(charts.begin(), charts.end(), [](const PackChart& c) { return !c.triangles.empty(); });
}

Status check_triangles(const std::vector<PackChart>& charts) {
  for (const PackChart& c : charts)
    for (const auto& t : c.triangles)
      for (std::uint32_t v : t)
        if (v >= c.points.size()) return fail(Errc::invalid_argument, "pack: a chart triangle index is out of range");
  return {};
}

}  // namespace

Result<PackResult> pack(const std::vector<PackChart>& charts, const PackOptions& options, RunContext& run) {
  UNFOLD_RETURN_IF_ERROR(check_input(charts, options));
  UNFOLD_RETURN_IF_ERROR(check_triangles(charts));
  if (options.mip_levels < 0 || options.mip_levels > 8)
    return fail(Errc::invalid_argument, "pack: mip_levels must be 0..8", "/mip_levels");
  if (charts.empty()) return PackResult{};
  if (options.texels_per_unit > 0.0) {
    if (!std::isfinite(options.texels_per_unit))
      return fail(Errc::invalid_argument, "pack: texels_per_unit must be finite", "/texels_per_unit");
    for (const PackChart& c : charts)
      if (c.triangles.empty())
        return fail(Errc::invalid_argument, "pack: a fixed texel density needs the charts' triangles");
    return raster_pack_pages(charts, options, run);
  }
  if (options.texels_per_unit < 0.0)
    return fail(Errc::invalid_argument, "pack: texels_per_unit must be > 0 (or 0 to fill the square)",
                "/texels_per_unit");
  PackOptions boxes = options;  // the box packer keeps the mip-level gap as a wider padding
  boxes.padding = raster_gap(options);
  if (options.resolution <= 2 * boxes.padding + 1) boxes.padding = options.padding;
  auto by_box = pack_boxes(charts, boxes, run);
  if (!rasterizable(charts)) return by_box;
  // The box layout's scale is nearly always feasible for the shapes: the raster search starts there.
  const double start = by_box ? by_box->scale * options.resolution : 0.0;
  auto packed = raster_pack(charts, options, start, run);
  if (packed || packed.error().code != Errc::unprocessable) return packed;
  return by_box;
}

}  // namespace unfold
