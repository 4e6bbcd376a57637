#include "metrics/page_raster.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <vector>

namespace unfold::metrics_detail {
namespace {

//! A triangle in texel coordinates of its page, counter-clockwise.
struct TexelTriangle {
  std::array<Eigen::Vector2d, 3> p;
  double twice_area = 0;
};

//! Edge k as E(q) = a qx + b qy + c, >= 0 on the inner side of the CCW triangle.
struct Edge {
  double a = 0, b = 0, c = 0;
  double at(double x, double y) const { return a * x + b * y + c; }
};

std::array<Edge, 3> edges_of(const TexelTriangle& t) {
  std::array<Edge, 3> e;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector2d& p = t.p[k];
    const Eigen::Vector2d& q = t.p[(k + 1) % 3];
    e[k].a = -(q.y() - p.y());
    e[k].b = q.x() - p.x();
    e[k].c = -(e[k].a * p.x() + e[k].b * p.y());
  }
  return e;
}

//! The triangle's texel-space corners on its page, or false when it has no (finite, non-zero) area.
bool to_texels(const UvLayout& layout, std::size_t t, int resolution, TexelTriangle& out) {
  const double offset = layout.udim && !layout.page.empty() ? static_cast<double>(layout.page[t]) : 0.0;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector2d& uv = layout.corner_uv[3 * t + k];
    out.p[k] = Eigen::Vector2d((uv.x() - offset) * resolution, uv.y() * resolution);
  }
  const Eigen::Vector2d u = out.p[1] - out.p[0], v = out.p[2] - out.p[0];
  out.twice_area = u.x() * v.y() - u.y() * v.x();
  if (!std::isfinite(out.twice_area) || out.twice_area == 0) return false;
  if (out.twice_area < 0) std::swap(out.p[1], out.p[2]), out.twice_area = -out.twice_area;
  return true;
}

struct Box {
  int x0, y0, x1, y1;  //!< inclusive texel range, clipped to the page
};

Box clip(double minx, double miny, double maxx, double maxy, int r) {
  return {std::max(0, static_cast<int>(std::ceil(minx))), std::max(0, static_cast<int>(std::ceil(miny))),
          std::min(r - 1, static_cast<int>(std::floor(maxx))), std::min(r - 1, static_cast<int>(std::floor(maxy)))};
}

//! The texels of [x0, x1] on a row where every edge's a x + k >= 0 might hold: a thin triangle's row is a
//! short stretch of its bounding box. Widened by a texel against rounding; an edge nearly parallel to the
//! row bounds nothing (its quotient would be inexact).
std::pair<int, int> row_span(const std::array<Edge, 3>& e, const std::array<double, 3>& k, int x0, int x1) {
  double lo = x0, hi = x1;
  for (int i = 0; i < 3; ++i) {
    if (!(std::abs(e[i].a) >= 1e-6 * std::abs(e[i].b))) continue;
    const double x = -k[i] / e[i].a;
    if (e[i].a > 0)
      lo = std::max(lo, x - 1.0);
    else
      hi = std::min(hi, x + 1.0);
  }
  if (!(lo <= hi)) return {x0, x0 - 1};
  return {static_cast<int>(std::ceil(lo)), static_cast<int>(std::floor(hi))};
}

//! The texels of a row where `holds` (the exact test) does, from row_span trimmed at both ends: each edge's
//! test is monotone in x even in floating point (a product and sums rounded monotonically), so the texels
//! that pass are one run, and only its ends need the test.
template <class Test>
std::pair<int, int> exact_run(const std::array<Edge, 3>& e, const std::array<double, 3>& k, int x0, int x1,
                              const Test& holds) {
  auto [a, b] = row_span(e, k, x0, x1);
  while (a <= b && !holds(a)) ++a;
  while (b >= a && !holds(b)) --b;
  return {a, b};
}

//! One page's grids: the centers covered, and the chart that touches each texel.
class PageGrid {
 public:
  explicit PageGrid(int resolution)
      : r_(resolution), covered_(static_cast<std::size_t>(resolution) * resolution, 0),
        owner_(covered_.size(), kNone) {}

  //! Clears the grids for the next page (they start clear: a page's fill costs as much as its raster).
  void reset() {
    if (covered_count_ == 0 && labels_ == 0) return;
    std::fill(covered_.begin(), covered_.end(), 0);
    std::fill(owner_.begin(), owner_.end(), kNone);
    conflict_ = false;
    labels_ = 0;
    first_label_ = kNone;
    covered_count_ = 0;
  }

  //! Centers inside the closed triangle (uvjudge uses a top-left rule; a grid counts a shared center once).
  void cover_centers(const TexelTriangle& t) {
    const auto e = edges_of(t);
    const auto [lo, hi] = bounds(t);
    const Box b = clip(lo.x() - 0.5, lo.y() - 0.5, hi.x() - 0.5, hi.y() - 0.5, r_);
    for (int y = b.y0; y <= b.y1; ++y) {
      const double qy = y + 0.5;
      std::array<double, 3> k;  // edge value at texel x: a x + k
      for (int i = 0; i < 3; ++i) k[i] = 0.5 * e[i].a + e[i].b * qy + e[i].c;
      const auto [x0, x1] = exact_run(e, k, b.x0, b.x1, [&](int x) {
        const double qx = x + 0.5;
        return e[0].at(qx, qy) >= 0 && e[1].at(qx, qy) >= 0 && e[2].at(qx, qy) >= 0;
      });
      std::uint8_t* row = covered_.data() + index(0, y);
      int fresh = 0;
      for (int x = x0; x <= x1; ++x) fresh += row[x] == 0;
      covered_count_ += fresh;
      if (x0 <= x1) std::fill(row + x0, row + x1 + 1, std::uint8_t{1});
    }
  }

  //! Texels whose closed square the closed triangle touches (separating axes: the box, then the 3 edges).
  void touch(const TexelTriangle& t, std::uint32_t chart) {
    const auto e = edges_of(t);
    const auto [lo, hi] = bounds(t);
    const Box b = clip(lo.x() - 1.0, lo.y() - 1.0, hi.x(), hi.y(), r_);
    const double slack = -1e-9 * (t.twice_area + 1);
    for (int y = b.y0; y <= b.y1; ++y) {
      std::array<double, 3> k;  // at the square's corner furthest along the edge's inner normal: a x + k
      for (int i = 0; i < 3; ++i)
        k[i] = (e[i].a > 0 ? e[i].a : 0.0) + e[i].b * (y + (e[i].b > 0 ? 1.0 : 0.0)) + e[i].c - slack;
      const auto [x0, x1] = exact_run(e, k, b.x0, b.x1, [&](int x) {
        for (const Edge& edge : e)
          if (edge.at(x + (edge.a > 0 ? 1.0 : 0.0), y + (edge.b > 0 ? 1.0 : 0.0)) < slack) return false;
        return true;
      });
      if (x0 <= x1) claim_run(y, x0, x1, chart);
    }
  }

  std::uint64_t covered() const { return covered_count_; }
  bool two_charts() const { return labels_ >= 2; }

  //! Squared distance of the closest texel centers of two charts (0 when two charts share a texel), or
  //! `cap2` when none is closer than that.
  int closest_pair(int cap2) const {
    if (conflict_) return 0;
    int best = cap2;
    for (int y = 0; y < r_; ++y)
      for (int x = 0; x < r_; ++x) {
        const std::uint32_t c = owner_[index(x, y)];
        if (c == kNone || !on_boundary(x, y, c)) continue;
        best = std::min(best, search_from(x, y, c, best));
      }
    return best;
  }

 private:
  int r_;
  std::vector<std::uint8_t> covered_;
  std::vector<std::uint32_t> owner_;
  bool conflict_ = false;
  int labels_ = 0;
  std::uint32_t first_label_ = kNone;
  std::uint64_t covered_count_ = 0;

  std::size_t index(int x, int y) const { return static_cast<std::size_t>(y) * r_ + x; }

  static std::pair<Eigen::Vector2d, Eigen::Vector2d> bounds(const TexelTriangle& t) {
    return {t.p[0].cwiseMin(t.p[1]).cwiseMin(t.p[2]), t.p[0].cwiseMax(t.p[1]).cwiseMax(t.p[2])};
  }

  //! Texels [x0, x1] of row y touched by `chart`. A texel another chart touched is a conflict, after which
  //! closest_pair reads no owner, so the last claim may overwrite it.
  void claim_run(int y, int x0, int x1, std::uint32_t chart) {
    std::uint32_t* row = owner_.data() + index(0, y);
    int foreign = 0;  // branch-free, so that the loop vectorizes
    for (int x = x0; x <= x1; ++x) {
      foreign |= (row[x] != kNone) & (row[x] != chart);
      row[x] = chart;
    }
    conflict_ |= foreign != 0;
    if (labels_ == 0) first_label_ = chart, labels_ = 1;
    else if (labels_ == 1 && chart != first_label_) labels_ = 2;
  }

  //! A texel with a 4-neighbour outside its chart: the closest pair of two charts is made of such texels.
  bool on_boundary(int x, int y, std::uint32_t c) const {
    const int dx[4] = {1, -1, 0, 0}, dy[4] = {0, 0, 1, -1};
    for (int k = 0; k < 4; ++k) {
      const int nx = x + dx[k], ny = y + dy[k];
      if (nx < 0 || ny < 0 || nx >= r_ || ny >= r_) continue;
      if (owner_[index(nx, ny)] != c) return true;
    }
    return false;
  }

  //! The closest texel of another chart within sqrt(best) (half window: each pair is seen from one side).
  int search_from(int x, int y, std::uint32_t c, int best) const {
    const int reach = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(best))));
    for (int dy = 0; dy <= reach && dy * dy < best; ++dy) {
      const int ny = y + dy;
      if (ny >= r_) break;
      for (int dx = dy == 0 ? 1 : -reach; dx <= reach; ++dx) {
        const int d2 = dx * dx + dy * dy, nx = x + dx;
        if (d2 >= best || nx < 0 || nx >= r_) continue;
        const std::uint32_t o = owner_[index(nx, ny)];
        if (o != kNone && o != c) best = d2;
      }
    }
    return best;
  }
};

}  // namespace

Result<RasterFigures> raster_figures(const UvLayout& layout, std::span<const std::uint32_t> chart, int resolution,
                                     const RunContext& run) {
  RasterFigures out;
  const std::size_t n = layout.triangles.size();
  std::uint32_t last = 0;
  for (std::size_t t = 0; t < n && !layout.page.empty(); ++t)
    if (chart[t] != kNone) last = std::max(last, layout.page[t]);
  out.pages = last + 1;
  // Triangles grouped by page, in input order within a page.
  std::vector<std::uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  if (!layout.page.empty())
    std::stable_sort(order.begin(), order.end(), [&](auto a, auto b) { return layout.page[a] < layout.page[b]; });
  PageGrid grid(resolution);
  const int cap2 = static_cast<int>(kGutterCap * kGutterCap) + 1;
  int best = cap2;
  bool any_pair = false;
  for (std::size_t k = 0; k < n;) {
    const std::uint32_t page = layout.page.empty() ? 0 : layout.page[order[k]];
    grid.reset();
    for (; k < n && (layout.page.empty() || layout.page[order[k]] == page); ++k) {
      if (k % 4096 == 0) UNFOLD_RETURN_IF_ERROR(run.check());
      const std::uint32_t t = order[k];
      TexelTriangle tri;
      if (chart[t] == kNone || !to_texels(layout, t, resolution, tri)) continue;
      grid.cover_centers(tri);
      grid.touch(tri, chart[t]);
    }
    UNFOLD_RETURN_IF_ERROR(run.check());
    out.covered += grid.covered();
    if (!grid.two_charts()) continue;
    any_pair = true;
    best = std::min(best, grid.closest_pair(best));
  }
  if (any_pair) {
    out.capped = best >= cap2;
    out.gutter = out.capped ? kGutterCap : std::sqrt(static_cast<double>(best));
  }
  return out;
}

}  // namespace unfold::metrics_detail
