#include "pack/chart_outline.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <utility>

#include "common/bucket_sort.h"

namespace unfold {
namespace {

//! Relative signed area below which a triangle counts as degenerate (the bound mark_triangle uses).
constexpr double kDegenerate = 1e-9;

double signed_area2(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  return (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
}

bool degenerate(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c, double area2) {
  const double longest = std::max({(b - a).squaredNorm(), (c - b).squaredNorm(), (a - c).squaredNorm()});
  return !(std::abs(area2) > kDegenerate * std::max(longest, 1e-30));
}

//! Marks the texels within kMaskSlack of segment pq, row by row: in each row's slab the segment spans an
//! exact x range.
void mark_segment(const Eigen::Vector2d& p, const Eigen::Vector2d& q, Bitmap& out) {
  const double s = kMaskSlack;
  const int r0 = std::max(0, floor_to_int(std::min(p.y(), q.y()) - s));
  const int r1 = std::min(out.height() - 1, floor_to_int(std::max(p.y(), q.y()) + s));
  const double dy = q.y() - p.y();
  if (std::abs(dy) < 1e-12) {
    const int xa = floor_to_int(std::min(p.x(), q.x()) - s);
    const int xb = floor_to_int(std::max(p.x(), q.x()) + s);
    for (int r = r0; r <= r1; ++r) out.set_run(r, xa, xb);
    return;
  }
  // A product with the reciprocal, not a division per row: the rounding it adds is far inside the slack.
  const double per_y = 1.0 / dy, dx = q.x() - p.x();
  for (int r = r0; r <= r1; ++r) {  // the segment clipped to the slab r - s <= y <= r + 1 + s
    const double ta = std::clamp((r - s - p.y()) * per_y, 0.0, 1.0),
                 tb = std::clamp((r + 1 + s - p.y()) * per_y, 0.0, 1.0);
    const double x0 = p.x() + ta * dx, x1 = p.x() + tb * dx;
    out.set_run(r, floor_to_int(std::min(x0, x1) - s), floor_to_int(std::max(x0, x1) + s));
  }
}

//! Sets the texels whose centers the directed edges wind around (nonzero rule), row by row. The crossings are
//! counted per row, then written into their row's slots: no sort moves them between rows, and a row holds few
//! (two for a simple outline), sorted by x in place. Crossings at one x may come in either order: the span
//! between them is at most the texel whose center the edge passes through, which the boundary holds anyway.
void fill_wound(const std::vector<Eigen::Vector2d>& q, const std::vector<std::array<std::uint32_t, 2>>& edges,
                Bitmap& out) {
  struct Crossing {
    double x;
    int dir;  // +1 upwards, -1 downwards
  };
  const int height = out.height();
  auto rows_crossed = [height](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    // rows whose center r + 0.5 lies in [lo, hi)
    const double lo = std::min(a.y(), b.y()), hi = std::max(a.y(), b.y());
    return std::pair{std::max(0, ceil_to_int(lo - 0.5)), std::min(height - 1, ceil_to_int(hi - 0.5) - 1)};
  };
  std::vector<int> end(static_cast<std::size_t>(height) + 1, 0);  // per row: counts, then where its slots end
  for (const auto& e : edges) {
    if (q[e[0]].y() == q[e[1]].y()) continue;
    const auto [r0, r1] = rows_crossed(q[e[0]], q[e[1]]);
    if (r0 <= r1) ++end[r0], --end[r1 + 1];
  }
  int total = 0;
  for (int r = 0, crossing = 0; r < height; ++r) crossing += end[r], end[r] = total, total += crossing;
  std::vector<Crossing> slots(static_cast<std::size_t>(total));
  for (const auto& e : edges) {
    const Eigen::Vector2d& a = q[e[0]];
    const Eigen::Vector2d& b = q[e[1]];
    if (a.y() == b.y()) continue;
    const int dir = b.y() > a.y() ? 1 : -1;
    const auto [r0, r1] = rows_crossed(a, b);
    const double per_y = 1.0 / (b.y() - a.y()), dx = b.x() - a.x();
    for (int r = r0; r <= r1; ++r) slots[end[r]++] = Crossing{a.x() + (r + 0.5 - a.y()) * per_y * dx, dir};
  }
  for (int r = 0, first = 0; r < height; first = end[r++]) {
    Crossing* row = slots.data() + first;
    const int n = end[r] - first;
    for (int i = 1; i < n; ++i)  // insertion sort by x
      for (int j = i; j > 0 && row[j].x < row[j - 1].x; --j) std::swap(row[j], row[j - 1]);
    int winding = 0;  // closed loops net zero on a row
    for (int i = 0; i + 1 < n; ++i) {
      winding += row[i].dir;
      // texel centers x + 0.5 in [row[i].x, row[i + 1].x]
      if (winding != 0) out.set_run(r, ceil_to_int(row[i].x - 0.5), floor_to_int(row[i + 1].x - 0.5));
    }
  }
}

}  // namespace

ChartOutline outline_of(const std::vector<Eigen::Vector2d>& points,
                        const std::vector<std::array<std::uint32_t, 3>>& triangles) {
  ChartOutline out;
  int turns = 0;  // +1: counter-clockwise seen so far, -1: clockwise, 0: none yet
  std::vector<std::pair<std::uint64_t, int>> directed;  // (min << 32 | max, +1 if min -> max else -1)
  for (const auto& t : triangles) {
    if (t[0] >= points.size() || t[1] >= points.size() || t[2] >= points.size()) continue;
    const double area2 = signed_area2(points[t[0]], points[t[1]], points[t[2]]);
    if (!degenerate(points[t[0]], points[t[1]], points[t[2]], area2)) {
      const int turn = area2 > 0 ? 1 : -1;
      if (turns != 0 && turn != turns) return out;  // both ways: not usable
      turns = turn;
    }
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = t[k], b = t[(k + 1) % 3];
      if (a == b) continue;
      directed.emplace_back((std::uint64_t{std::min(a, b)} << 32) | std::max(a, b), a < b ? 1 : -1);
    }
  }
  if (turns == 0) return out;
  // By edge (lo << 32 | hi), in linear time: bucketed on lo (the directions within an edge are only summed).
  bucket_sort(directed, points.size(), [](const auto& d) { return d.first >> 32; }, std::less<>());
  std::vector<std::uint32_t> local(points.size(), UINT32_MAX);
  auto local_of = [&](std::uint32_t v) {
    if (local[v] == UINT32_MAX) local[v] = static_cast<std::uint32_t>(out.points.size()), out.points.push_back(points[v]);
    return local[v];
  };
  for (std::size_t i = 0; i < directed.size();) {
    std::size_t j = i;
    int net = 0;
    for (; j < directed.size() && directed[j].first == directed[i].first; ++j) net += directed[j].second;
    const auto lo = static_cast<std::uint32_t>(directed[i].first >> 32), hi = static_cast<std::uint32_t>(directed[i].first);
    for (; net > 0; --net) out.edges.push_back({local_of(lo), local_of(hi)});
    for (; net < 0; ++net) out.edges.push_back({local_of(hi), local_of(lo)});
    i = j;
  }
  out.usable = !out.edges.empty();
  return out;
}

namespace {

//! The outline's points in the frame of its mask at `rotation` and `scale` (rasterize_outline's), with the
//! mask's size (0 x 0 when it fits no atlas) and shift.
struct TurnedOutline {
  std::vector<Eigen::Vector2d> q;
  Eigen::Vector2d shift = Eigen::Vector2d::Zero();
  int width = 0, height = 0;
};

TurnedOutline turned_outline(const ChartOutline& outline, double rotation, double scale, int max_side) {
  TurnedOutline out;
  const double c = std::cos(rotation), s = std::sin(rotation);
  out.q.resize(outline.points.size());
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(INFINITY), hi = Eigen::Vector2d::Constant(-INFINITY);
  for (std::size_t i = 0; i < out.q.size(); ++i) {
    out.q[i] = turned_point(outline.points[i], c, s, scale);
    lo = lo.cwiseMin(out.q[i]), hi = hi.cwiseMax(out.q[i]);
  }
  if (out.q.empty()) return out;
  out.shift = Eigen::Vector2d::Constant(2 * kMaskSlack) - lo;
  const auto [width, height] = mask_dims(lo, hi, max_side);
  out.width = width, out.height = height;
  if (out.width == 0) return out;
  for (Eigen::Vector2d& p : out.q) p += out.shift;
  return out;
}

//! How far inside its crossings a chord's texels start: far beyond the rasterizers' rounding, so that the
//! chart surely touches them.
constexpr double kChordInside = 0.01;

//! A crossing of the outline with a row's center: the row's index among those sampled, x, and +1 upwards or
//! -1 downwards (as fill_wound counts them).
struct RowCrossing {
  std::size_t row;
  double x;
  int dir;
  bool operator<(const RowCrossing& o) const { return row != o.row ? row < o.row : x < o.x; }
};

//! The longest stretch of `row` that the directed edges wind around, from its crossings in x order, shrunk
//! by kChordInside at both ends, in texels clipped to [0, width).
MaskChord longest_chord(int row, const RowCrossing* first, const RowCrossing* last, int width) {
  MaskChord best{row, 0, -1};
  int winding = 0;
  for (const RowCrossing* c = first; c + 1 < last; ++c) {
    winding += c->dir;
    if (winding == 0) continue;
    const MaskChord chord{row, std::max(0, floor_to_int(c->x + kChordInside)),
                          std::min(width - 1, floor_to_int((c + 1)->x - kChordInside))};
    if (chord.length() > best.length()) best = chord;
  }
  return best;
}

}  // namespace

ChartMask rasterize_outline(const ChartOutline& outline, double rotation, double scale, int max_side) {
  ChartMask mask;
  TurnedOutline turned = turned_outline(outline, rotation, scale, max_side);
  if (turned.q.empty()) return mask;
  mask.shift = turned.shift;
  if (turned.width == 0) return mask;
  mask.bits = Bitmap(turned.width, turned.height);
  for (const auto& e : outline.edges) mark_segment(turned.q[e[0]], turned.q[e[1]], mask.bits);
  fill_wound(turned.q, outline.edges, mask.bits);
  return mask;
}

MaskChords mask_chords(const ChartOutline& outline, double rotation, double scale, int max_side, int rows) {
  const TurnedOutline turned = turned_outline(outline, rotation, scale, max_side);
  MaskChords result{turned.width, turned.height, {}};
  if (turned.width == 0) return result;
  std::vector<MaskChord>& out = result.chords;
  std::vector<int> row;  // increasing
  for (int k = 0; k < rows; ++k)
    if (const int r = static_cast<int>((k + 0.5) * turned.height / rows); row.empty() || row.back() != r)
      row.push_back(r);
  // One pass over the edges: each crossing goes to the rows whose centers the edge spans.
  std::vector<RowCrossing> crossings;
  crossings.reserve(2 * row.size() + 8);
  for (const auto& e : outline.edges) {
    const Eigen::Vector2d& a = turned.q[e[0]];
    const Eigen::Vector2d& b = turned.q[e[1]];
    const double lo = std::min(a.y(), b.y()), hi = std::max(a.y(), b.y());
    for (std::size_t k = 0; k < row.size() && row[k] + 0.5 < hi; ++k)
      if (const double y = row[k] + 0.5; y >= lo)
        crossings.push_back(
            {k, a.x() + (y - a.y()) / (b.y() - a.y()) * (b.x() - a.x()), b.y() > a.y() ? 1 : -1});
  }
  std::sort(crossings.begin(), crossings.end());
  for (auto first = crossings.begin(); first != crossings.end();) {
    const auto last =
        std::find_if(first, crossings.end(), [&](const RowCrossing& c) { return c.row != first->row; });
    if (const MaskChord chord =
            longest_chord(row[first->row], &*first, &*first + (last - first), turned.width);
        chord.length() > 0)
      out.push_back(chord);
    first = last;
  }
  std::sort(out.begin(), out.end(),
            [](const MaskChord& a, const MaskChord& b) { return a.length() > b.length(); });
  return result;
}

}  // namespace unfold
