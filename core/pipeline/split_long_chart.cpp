#include "pipeline/split_long_chart.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <utility>

#include "pack/min_area_box.h"
#include "param/chart_util.h"

namespace unfold {
namespace {

//! A piece is cut again only when it is this much longer than max_aspect: bands follow the faces, so a
//! piece's ends are ragged by up to a face and its box can exceed the band's length a little.
constexpr double kRecutSlack = 1.25;

//! The UVs of the vertices the chart's triangles use.
std::vector<Eigen::Vector2d> used_uvs(const FlatChart& flat) {
  std::vector<char> used(flat.uv.uv.size(), 0);
  for (const Triangle& t : flat.chart.triangles) used[t[0]] = used[t[1]] = used[t[2]] = 1;
  std::vector<Eigen::Vector2d> points;
  for (std::size_t v = 0; v < used.size(); ++v)
    if (used[v]) points.push_back(flat.uv.uv[v]);
  return points;
}

// The sides of the minimum-area bounding rectangle of `points` (at least 3).
Eigen::Vector2d min_box_size(const std::vector<Eigen::Vector2d>& points) {
  const double angle = min_area_rotation(points), c = std::cos(angle), s = std::sin(angle);
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(INFINITY), hi = Eigen::Vector2d::Constant(-INFINITY);
  for (const Eigen::Vector2d& p : points) {
    const Eigen::Vector2d q(c * p.x() - s * p.y(), s * p.x() + c * p.y());
    lo = lo.cwiseMin(q), hi = hi.cwiseMax(q);
  }
  return hi - lo;
}

//! Pieces for a chart of aspect A: sqrt(A), so that each is A/k ~ k long and the pieces stack into a square;
//! more would only cost charts and seams (a thin cylinder became 367 charts when every piece had to be
//! under max_aspect). Never more than the faces laid end to end along the axis (`face_lengths`): thinner
//! bands would shatter the chart into single faces.
std::size_t piece_count(double aspect, double face_lengths) {
  const double k = std::ceil(std::sqrt(aspect));
  return static_cast<std::size_t>(std::max(1.0, std::min(k, std::floor(face_lengths))));
}

//! Union-find over triangles, roots at the smallest index (so components are named deterministically).
struct Components {
  std::vector<std::uint32_t> parent;
  explicit Components(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
  std::uint32_t find(std::uint32_t a) {
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
  }
  void join(std::uint32_t a, std::uint32_t b) {
    a = find(a), b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

//! Per triangle, its piece: triangles of one band that share a chart edge are joined. Pieces are numbered by
//! band, then by their first triangle. Returns the piece count.
std::size_t label_pieces(const Chart& chart, const std::vector<std::uint32_t>& band,
                         std::vector<std::uint32_t>& piece) {
  const std::size_t n = chart.triangles.size();
  std::vector<std::pair<std::uint64_t, std::uint32_t>> edges;  // undirected edge key, triangle
  edges.reserve(3 * n);
  for (std::uint32_t t = 0; t < n; ++t)
    for (int k = 0; k < 3; ++k) {
      const std::uint64_t a = chart.triangles[t][k], b = chart.triangles[t][(k + 1) % 3];
      edges.push_back({std::min(a, b) << 32 | std::max(a, b), t});
    }
  std::sort(edges.begin(), edges.end());
  Components components(n);
  for (std::size_t i = 1; i < edges.size(); ++i)
    if (edges[i].first == edges[i - 1].first && band[edges[i].second] == band[edges[i - 1].second])
      components.join(edges[i].second, edges[i - 1].second);
  std::vector<std::pair<std::uint32_t, std::uint32_t>> roots;  // (band, root) of each component
  for (std::uint32_t t = 0; t < n; ++t)
    if (components.find(t) == t) roots.push_back({band[t], t});
  std::sort(roots.begin(), roots.end());
  std::vector<std::uint32_t> index_of_root(n, 0);
  for (std::uint32_t i = 0; i < roots.size(); ++i) index_of_root[roots[i].second] = i;
  piece.resize(n);
  for (std::uint32_t t = 0; t < n; ++t) piece[t] = index_of_root[components.find(t)];
  return roots.size();
}

//! The triangles labelled `which` as a chart of their own: vertices renumbered in order of first use.
FlatChart extract_piece(const FlatChart& flat, const std::vector<std::uint32_t>& piece, std::uint32_t which) {
  const Chart& chart = flat.chart;
  FlatChart out;
  out.uv.iterations = flat.uv.iterations;
  out.uv.residual = flat.uv.residual;
  std::vector<VertexIndex> local(chart.positions.size(), kNone);
  for (std::size_t t = 0; t < chart.triangles.size(); ++t) {
    if (piece[t] != which) continue;
    Triangle tri;
    for (int k = 0; k < 3; ++k) {
      const VertexIndex v = chart.triangles[t][k];
      if (local[v] == kNone) {
        local[v] = static_cast<VertexIndex>(out.chart.positions.size());
        out.chart.positions.push_back(chart.positions[v]);
        out.chart.to_mesh_vertex.push_back(chart.to_mesh_vertex[v]);
        out.uv.uv.push_back(flat.uv.uv[v]);
      }
      tri[k] = local[v];
    }
    out.chart.triangles.push_back(tri);
    out.chart.to_mesh_face.push_back(chart.to_mesh_face[t]);
  }
  return out;
}

//! Where each triangle lies along the long axis of the chart's minimum-area box.
struct AxisSpan {
  std::vector<double> centroid;  //!< per triangle, its UV centroid projected onto the axis
  double lo = INFINITY, hi = -INFINITY;  //!< the chart's extent on the axis
  double face_length = 0.0;              //!< the triangles' mean extent on the axis
};

AxisSpan span_along(const FlatChart& flat, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  AxisSpan span;
  span.centroid.reserve(flat.chart.triangles.size());
  for (const Triangle& t : flat.chart.triangles) {
    double x[3];
    for (int k = 0; k < 3; ++k) x[k] = c * flat.uv.uv[t[k]].x() - s * flat.uv.uv[t[k]].y();
    const auto [lo, hi] = std::minmax({x[0], x[1], x[2]});
    span.centroid.push_back((x[0] + x[1] + x[2]) / 3.0);
    span.lo = std::min(span.lo, lo), span.hi = std::max(span.hi, hi);
    span.face_length += (hi - lo) / double(flat.chart.triangles.size());
  }
  return span;
}

//! The chart cut once into `bands` equal bands across the axis; empty when a piece would not be a disc.
std::vector<FlatChart> cut_into_bands(const FlatChart& flat, const AxisSpan& span, std::size_t bands) {
  std::vector<std::uint32_t> band(span.centroid.size());
  for (std::size_t t = 0; t < band.size(); ++t) {
    const double b = std::floor((span.centroid[t] - span.lo) / (span.hi - span.lo) * double(bands));
    band[t] = static_cast<std::uint32_t>(std::clamp(b, 0.0, double(bands - 1)));
  }
  std::vector<std::uint32_t> piece;
  const std::size_t count = label_pieces(flat.chart, band, piece);
  if (count < 2) return {};
  std::vector<FlatChart> pieces;
  for (std::uint32_t p = 0; p < count; ++p) {
    pieces.push_back(extract_piece(flat, piece, p));
    if (!param_detail::disc_boundary_loop(pieces.back().chart, "split_long_chart")) return {};
  }
  return pieces;
}

// The chart's UV area over the area of its minimum-area box (0 when the box has no area).
double box_fill(const FlatChart& flat) {
  const std::vector<Eigen::Vector2d> points = used_uvs(flat);
  if (points.size() < 3) return 0.0;
  const double box = min_box_size(points).prod();
  return box > 0.0 && std::isfinite(box) ? uv_area(flat) / box : 0.0;
}

// Cuts the chart when its aspect A exceeds `cut_above` into pieces of aspect about sqrt(A), and again each
// piece that stays longer than kRecutSlack times that (a band across a curved strip can be long itself).
std::vector<FlatChart> split_longer_than(const FlatChart& flat, const LongChartOptions& options,
                                         double cut_above) {
  if (flat.chart.triangles.size() < 2) return {flat};
  const std::vector<Eigen::Vector2d> points = used_uvs(flat);
  const double aspect = min_box_aspect(points);
  if (aspect <= cut_above) return {flat};
  const AxisSpan span = span_along(flat, min_area_rotation(points));
  if (span.hi - span.lo <= options.min_length) return {flat};
  const std::size_t bands = piece_count(aspect, (span.hi - span.lo) / std::max(span.face_length, 1e-300));
  if (bands < 2) return {flat};
  std::vector<FlatChart> pieces = cut_into_bands(flat, span, bands);
  if (pieces.empty()) return {flat};
  std::vector<FlatChart> out;
  for (FlatChart& piece : pieces)
    for (FlatChart& part : split_longer_than(piece, options, std::max(cut_above, std::sqrt(aspect)) * kRecutSlack))
      out.push_back(std::move(part));
  return out;
}

}  // namespace

double min_box_aspect(const std::vector<Eigen::Vector2d>& points) {
  if (points.size() < 3) return 0.0;
  const Eigen::Vector2d e = min_box_size(points);
  const double shorter = std::min(e.x(), e.y()), longer = std::max(e.x(), e.y());
  return shorter > 0.0 && std::isfinite(longer) ? longer / shorter : 0.0;
}

std::vector<FlatChart> split_long_chart(const FlatChart& flat, const LongChartOptions& options) {
  if (options.max_aspect <= 0.0) return {flat};
  if (options.rectangle_min_length > options.min_length && box_fill(flat) >= options.rectangle_fill) {
    LongChartOptions rectangle = options;
    rectangle.min_length = options.rectangle_min_length;
    return split_longer_than(flat, rectangle, options.max_aspect);
  }
  return split_longer_than(flat, options, options.max_aspect);
}

}  // namespace unfold
