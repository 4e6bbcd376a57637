//! measure_atlas: uvjudge's per-primitive analysis (lib/metrics.mjs, lib/judge.mjs) on one UvLayout.

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <numbers>
#include <numeric>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "common/bucket_sort.h"
#include "metrics/boundary_certificate.h"
#include "metrics/metrics.h"
#include "metrics/overlap_search.h"
#include "metrics/page_raster.h"
#include "metrics/uv_triangle.h"

namespace unfold {
namespace {

using metrics_detail::Corners3d;
using metrics_detail::TriangleDistortion;
using metrics_detail::UvCorners;

constexpr std::uint8_t kHasUv = 1, kZero3d = 2, kDegenerateUv = 4, kIncluded = 8;
//! Triangles classified per task (each polls once): small enough that two threads share a small mesh's
//! (the 9k-triangle torus: 1.9 -> 1.2 ms).
constexpr std::size_t kTrianglesPerTask = 1 << 12;

//! Everything measured per triangle, plus the welding and chart labels.
struct Analysis {
  std::vector<std::uint8_t> flags;
  std::vector<double> a3, a2;
  std::vector<TriangleDistortion> distortion;
  std::vector<std::uint32_t> position_id;  //!< per vertex: quantised position
  std::vector<std::uint32_t> corner_id;    //!< per corner: quantised (position, UV); kNone without UV
  std::vector<std::uint32_t> chart;        //!< per triangle; kNone without UV
  std::uint32_t charts = 0;
  double sum_a3 = 0, sum_a2 = 0;
};

Status validate(const UvLayoutView& layout) {
  if (layout.corner_uv.size() != 3 * layout.triangles.size())
    return fail(Errc::invalid_argument, "metrics: corner_uv must hold 3 UVs per triangle");
  if (!layout.page.empty() && layout.page.size() != layout.triangles.size())
    return fail(Errc::invalid_argument, "metrics: page must hold one page per triangle (or be empty)");
  for (const auto& t : layout.triangles)
    for (auto v : t)
      if (v >= layout.positions.size())
        return fail(Errc::invalid_argument, "metrics: vertex index out of range");
  return {};
}

Corners3d corners_3d(const UvLayoutView& layout, std::size_t t) {
  const auto& tri = layout.triangles[t];
  return {layout.positions[tri[0]], layout.positions[tri[1]], layout.positions[tri[2]]};
}

UvCorners corners_uv(const UvLayoutView& layout, std::size_t t) {
  return {layout.corner_uv[3 * t], layout.corner_uv[3 * t + 1], layout.corner_uv[3 * t + 2]};
}

bool finite_uv(const Eigen::Vector2d& uv) { return std::isfinite(uv.x()) && std::isfinite(uv.y()); }

//! Flags and Sander's distortion of triangles [first, last), their areas known.
void classify_triangles(const UvLayoutView& layout, Analysis& an, double zero3, double zero2,
                        std::size_t first, std::size_t last) {
  for (std::size_t t = first; t < last; ++t) {
    auto& f = an.flags[t];
    if (an.a3[t] == 0 || an.a3[t] <= zero3) f |= kZero3d;
    if (!(f & kHasUv)) continue;
    const double a = std::abs(an.a2[t]);
    if (a == 0 || a <= zero2) f |= kDegenerateUv;
    if (f & (kZero3d | kDegenerateUv)) continue;
    const auto uv = corners_uv(layout, t);
    const double twice =
        (uv[1].x() - uv[0].x()) * (uv[2].y() - uv[0].y()) - (uv[2].x() - uv[0].x()) * (uv[1].y() - uv[0].y());
    if (twice == 0) {
      f |= kDegenerateUv;
      continue;
    }
    an.distortion[t] = metrics_detail::triangle_distortion(corners_3d(layout, t), uv, an.a3[t]);
    f |= kIncluded;
  }
}

//! Areas, the zero / degenerate classification and Sander's per-triangle distortion.
Status analyse_triangles(const UvLayoutView& layout, Analysis& an, const RunContext& run) {
  const std::size_t n = layout.triangles.size();
  an.flags.assign(n, 0);
  an.a3.assign(n, 0.0);
  an.a2.assign(n, 0.0);
  an.distortion.assign(n, {});
  for (std::size_t t = 0; t < n; ++t) {
    an.a3[t] = metrics_detail::area_3d(corners_3d(layout, t));
    an.sum_a3 += an.a3[t];
    const auto uv = corners_uv(layout, t);
    if (!finite_uv(uv[0]) || !finite_uv(uv[1]) || !finite_uv(uv[2])) continue;
    const double a2 = metrics_detail::signed_uv_area(uv);
    an.a2[t] = std::isfinite(a2) ? a2 : 0.0;
    an.sum_a2 += std::abs(an.a2[t]);
    an.flags[t] = kHasUv;
  }
  const double zero3 = metrics_detail::kRelZero * an.sum_a3, zero2 = metrics_detail::kRelZero * an.sum_a2;
  // Each triangle's classification and distortion depend on it alone: blocks of them run as tasks.
  const std::size_t blocks = (n + kTrianglesPerTask - 1) / kTrianglesPerTask;
  std::vector<Status> status(blocks);
  run.executor().parallel_for(blocks, [&](std::size_t b) {
    status[b] = run.check();
    if (status[b]) classify_triangles(layout, an, zero3, zero2, b * kTrianglesPerTask,
                                      std::min(n, (b + 1) * kTrianglesPerTask));
  });
  for (const Status& s : status) UNFOLD_RETURN_IF_ERROR(s);
  return {};
}

//! Ids such that equal keys (and only those) get equal ids; `unique` keys never equal anything.
struct WeldKey {
  std::int64_t a = 0, b = 0, c = 0;
  std::uint32_t unique = 0;  //!< index + 1 for non-finite data, else 0
  std::uint32_t index = 0;
  auto tie() const { return std::tuple(a, b, c, unique); }
};

std::vector<std::uint32_t> weld(std::vector<WeldKey> keys, std::size_t count) {
  std::sort(keys.begin(), keys.end(), [](const WeldKey& x, const WeldKey& y) {
    return std::tuple(x.a, x.b, x.c, x.unique, x.index) < std::tuple(y.a, y.b, y.c, y.unique, y.index);
  });
  std::vector<std::uint32_t> ids(count, kNone);
  std::uint32_t next = 0;
  for (std::size_t i = 0; i < keys.size(); ++i) {
    if (i > 0 && keys[i].tie() != keys[i - 1].tie()) ++next;
    ids[keys[i].index] = next;
  }
  return ids;
}

std::int64_t quantise(double x, double step) {
  constexpr double kLimit = 9.0e18;  // inside int64; only reached with a zero-size bbox (step 1e-30)
  return static_cast<std::int64_t>(std::clamp(metrics_detail::js_round(x / step), -kLimit, kLimit));
}

//! Positions on a grid of 1e-6 × the bbox diagonal of the referenced vertices.
void weld_positions(const UvLayoutView& layout, Analysis& an) {
  std::vector<char> referenced(layout.positions.size(), 0);
  for (const auto& t : layout.triangles)
    for (auto v : t) referenced[v] = 1;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo;
  for (std::size_t v = 0; v < layout.positions.size(); ++v) {
    if (!referenced[v] || !layout.positions[v].allFinite()) continue;
    lo = lo.cwiseMin(layout.positions[v]);
    hi = hi.cwiseMax(layout.positions[v]);
  }
  const double diag = (hi.array() >= lo.array()).all() ? (hi - lo).norm() : 0.0;
  const double step = diag > 0 ? diag * metrics_detail::kWeldRel : 1e-30;
  std::vector<WeldKey> keys(layout.positions.size());
  for (std::size_t v = 0; v < keys.size(); ++v) {
    const auto& p = layout.positions[v];
    keys[v].index = static_cast<std::uint32_t>(v);
    if (!p.allFinite()) {
      keys[v].unique = static_cast<std::uint32_t>(v + 1);
      continue;
    }
    keys[v].a = quantise(p.x(), step), keys[v].b = quantise(p.y(), step), keys[v].c = quantise(p.z(), step);
  }
  an.position_id = weld(std::move(keys), layout.positions.size());
}

//! UV extent over the corners of triangles with UVs.
double uv_extent(const UvLayoutView& layout, const Analysis& an) {
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(INFINITY), hi = -lo;
  for (std::size_t t = 0; t < layout.triangles.size(); ++t) {
    if (!(an.flags[t] & kHasUv)) continue;
    for (int k = 0; k < 3; ++k) {
      lo = lo.cwiseMin(layout.corner_uv[3 * t + k]);
      hi = hi.cwiseMax(layout.corner_uv[3 * t + k]);
    }
  }
  return (hi.array() >= lo.array()).all() ? (hi - lo).maxCoeff() : 0.0;
}

//! The corners (3 t + k) of the triangles with UVs grouped by a key of their vertex, below `keys`.
template <class KeyOfVertex>
IndexGroups group_corners(const UvLayoutView& layout, const Analysis& an, std::size_t keys,
                          KeyOfVertex key_of) {
  return group_indices(3 * layout.triangles.size(), keys, [&](std::size_t c) {
    return an.flags[c / 3] & kHasUv ? std::size_t{key_of(layout.triangles[c / 3][c % 3])} : kSkipIndex;
  });
}

//! The corners of the triangles with UVs grouped by their quantised position (group p: position id p).
IndexGroups corners_by_position(const UvLayoutView& layout, const Analysis& an) {
  return group_corners(layout, an, layout.positions.size(), [&](VertexIndex v) { return an.position_id[v]; });
}

//! Each edge of the triangles with UVs whose lower quantised position is p, once, from the corners of group p
//! of `groups` (corners_by_position): sink(lower, upper, first, q) with `lower` the edge's corner at p,
//! `upper` its other corner, at position q, and `first` the edge's first corner in its triangle. With
//! `same_position`, an edge with both ends at p too (from its first corner).
template <class Sink>
void edges_from_position(const UvLayoutView& layout, const IndexGroups& groups, const Analysis& an,
                         std::size_t p, bool same_position, const Sink& sink) {
  for (std::uint32_t i = groups.start[p]; i < groups.start[p + 1]; ++i) {
    const std::uint32_t c = groups.items[i], t = c / 3, k = c % 3;
    const std::uint32_t next = 3 * t + (k + 1) % 3, prev = 3 * t + (k + 2) % 3;
    const auto& tri = layout.triangles[t];
    const std::uint32_t ahead = an.position_id[tri[(k + 1) % 3]], behind = an.position_id[tri[(k + 2) % 3]];
    if (ahead > p || (same_position && ahead == p)) sink(c, next, c, ahead);  // the edge from c
    if (behind > p) sink(c, prev, prev, behind);                              // the edge into c
  }
}

//! Corners on (quantised position, UV on a grid of 1e-6 × max(1, UV extent)), with the ids a sort of the
//! keys (position id, u, v, corner) would give: only each position's few corners are sorted (`groups`:
//! corners_by_position). Sorting the 4.2M key records of a 1.4M-triangle mesh, even bucketed on the
//! position, took 1 s, half of the metrics.
void weld_corners(const UvLayoutView& layout, const IndexGroups& groups, Analysis& an) {
  const double step = metrics_detail::kWeldRel * std::max(1.0, uv_extent(layout, an));
  an.corner_id.assign(layout.corner_uv.size(), kNone);
  std::vector<std::tuple<std::int64_t, std::int64_t, std::uint32_t>> group;  // (u, v, corner)
  std::uint32_t next = 0;
  bool first = true;
  for (std::size_t p = 0; p + 1 < groups.start.size(); ++p) {
    group.clear();
    for (std::uint32_t i = groups.start[p]; i < groups.start[p + 1]; ++i) {
      const Eigen::Vector2d& uv = layout.corner_uv[groups.items[i]];
      group.emplace_back(quantise(uv.x(), step), quantise(uv.y(), step), groups.items[i]);
    }
    std::sort(group.begin(), group.end());
    for (std::size_t j = 0; j < group.size(); ++j) {
      const bool same = j > 0 && std::get<0>(group[j]) == std::get<0>(group[j - 1]) &&
                        std::get<1>(group[j]) == std::get<1>(group[j - 1]);
      if (!first && !same) ++next;  // a new key: a new id
      first = false;
      an.corner_id[std::get<2>(group[j])] = next;
    }
  }
}

std::uint32_t find_root(std::vector<std::uint32_t>& parent, std::uint32_t x) {
  while (parent[x] != x) x = parent[x] = parent[parent[x]];
  return x;
}

//! Connected components through edges whose endpoints agree in quantised position and UV. Each edge is found
//! from the corners of its lower position (`groups`: corners_by_position; corner ids refine positions, so the
//! edges with one pair of ids come from one position), and one position's edges are sorted alone: a record
//! per edge of a 1.4M-triangle mesh, sorted by its lower id, were 80 MB of fresh pages. Whatever the order of
//! the unions, a component's root is its first triangle, so the labels are those of any order.
Status label_charts(const UvLayoutView& layout, const IndexGroups& groups, Analysis& an,
                    const RunContext& run) {
  const std::size_t n = layout.triangles.size();
  std::vector<std::uint32_t> parent(n);
  std::iota(parent.begin(), parent.end(), 0u);
  struct EdgeRecord {
    std::uint32_t a, b, t;  //!< the lower and the higher corner id, the triangle
  };
  std::vector<EdgeRecord> edges;
  for (std::size_t p = 0; p + 1 < groups.start.size(); ++p) {
    if (p % 65536 == 0) UNFOLD_RETURN_IF_ERROR(run.check());
    edges.clear();
    edges_from_position(layout, groups, an, p, true,
                        [&](std::uint32_t lower, std::uint32_t upper, std::uint32_t first, std::uint32_t) {
                          const std::uint32_t a = an.corner_id[lower], b = an.corner_id[upper];
                          if (a != b) edges.push_back({std::min(a, b), std::max(a, b), first / 3});
                        });
    std::sort(edges.begin(), edges.end(), [](const EdgeRecord& x, const EdgeRecord& y) {
      return std::tie(x.a, x.b, x.t) < std::tie(y.a, y.b, y.t);
    });
    for (std::size_t i = 1; i < edges.size(); ++i) {
      if (edges[i].a != edges[i - 1].a || edges[i].b != edges[i - 1].b) continue;
      const auto r1 = find_root(parent, edges[i].t), r2 = find_root(parent, edges[i - 1].t);
      if (r1 != r2) parent[std::max(r1, r2)] = std::min(r1, r2);
    }
  }
  an.chart.assign(n, kNone);
  std::vector<std::uint32_t> chart_of_root(n, kNone);
  for (std::size_t t = 0; t < n; ++t) {
    if (!(an.flags[t] & kHasUv)) continue;
    auto& c = chart_of_root[find_root(parent, static_cast<std::uint32_t>(t))];
    if (c == kNone) c = an.charts++;
    an.chart[t] = c;
  }
  return {};
}

//! Per-chart sums: areas, majority orientation, and the distortion sums (unnormalised).
struct ChartSums {
  std::uint64_t triangles = 0, flipped = 0;
  double a2 = 0, a3 = 0, signed_a2 = 0;
  double incl_a2 = 0, incl_a3 = 0, l2 = 0, max_big = 0, qc = 0;
};

std::vector<ChartSums> chart_sums(const Analysis& an) {
  std::vector<ChartSums> sums(an.charts);
  for (std::size_t t = 0; t < an.flags.size(); ++t) {
    if (an.chart[t] == kNone) continue;
    auto& c = sums[an.chart[t]];
    ++c.triangles;
    c.a2 += std::abs(an.a2[t]);
    c.a3 += an.a3[t];
    if (!(an.flags[t] & kDegenerateUv)) c.signed_a2 += an.a2[t];
    if (!(an.flags[t] & kIncluded)) continue;
    const auto& d = an.distortion[t];
    c.incl_a2 += std::abs(an.a2[t]);
    c.incl_a3 += an.a3[t];
    c.l2 += 0.5 * (d.big + d.small) * an.a3[t];
    c.max_big = std::max(c.max_big, d.big);
    c.qc += d.qc * an.a3[t];
  }
  for (std::size_t t = 0; t < an.flags.size(); ++t) {
    if (an.chart[t] == kNone || (an.flags[t] & kDegenerateUv)) continue;
    auto& c = sums[an.chart[t]];
    const bool positive_majority = c.signed_a2 >= 0;
    if ((an.a2[t] > 0) != positive_majority) ++c.flipped;
  }
  return sums;
}

//! Seams: edges welded by position whose triangles disagree on the UVs of the endpoints or on the chart. Each
//! edge is found from the corners of its lower position (`groups`: corners_by_position), and one position's
//! edges are sorted alone, by (upper position, first corner): the order, and so the sum, of one sort of every
//! edge's record, which on a 1.4M-triangle mesh were 100 MB of fresh pages.
double seam_length(const UvLayoutView& layout, const IndexGroups& groups, const Analysis& an) {
  struct SeamRecord {
    std::uint32_t pb, ua, ub, chart, corner;  //!< corner: the edge's first corner in its triangle
  };
  std::vector<SeamRecord> recs;
  double length = 0;
  for (std::size_t p = 0; p + 1 < groups.start.size(); ++p) {
    recs.clear();
    edges_from_position(
        layout, groups, an, p, false,
        [&](std::uint32_t lower, std::uint32_t upper, std::uint32_t first, std::uint32_t q) {
          recs.push_back({q, an.corner_id[lower], an.corner_id[upper], an.chart[first / 3], first});
        });
    std::sort(recs.begin(), recs.end(), [](const SeamRecord& x, const SeamRecord& y) {
      return std::tie(x.pb, x.corner) < std::tie(y.pb, y.corner);
    });
    for (std::size_t s = 0; s < recs.size();) {
      std::size_t e = s + 1;
      bool differs = false;
      for (; e < recs.size() && recs[e].pb == recs[s].pb; ++e)
        differs |= recs[e].ua != recs[s].ua || recs[e].ub != recs[s].ub || recs[e].chart != recs[s].chart;
      if (differs) {
        const std::uint32_t t = recs[s].corner / 3, k = recs[s].corner % 3;
        length +=
            (layout.positions[layout.triangles[t][k]] - layout.positions[layout.triangles[t][(k + 1) % 3]])
                .norm();
      }
      s = e;
    }
  }
  return length;
}

//! Distinct (vertex, UV) pairs used by triangles with UVs (-0 and +0 alike), and how many lie inside
//! [0,1]^2: per vertex, among its few corners, as weld_corners does (not one sort of every corner's record).
void count_uv_vertices(const UvLayoutView& layout, const Analysis& an, AtlasMetrics& m) {
  const IndexGroups groups =
      group_corners(layout, an, layout.positions.size(), [](VertexIndex v) { return v; });
  constexpr double tol = metrics_detail::kInsideTol;
  std::vector<std::pair<double, double>> uvs;
  m.uv_vertices = m.uv_inside = 0;
  for (std::size_t v = 0; v + 1 < groups.start.size(); ++v) {
    uvs.clear();
    for (std::uint32_t i = groups.start[v]; i < groups.start[v + 1]; ++i) {
      const Eigen::Vector2d& uv = layout.corner_uv[groups.items[i]];
      uvs.emplace_back(uv.x() + 0.0, uv.y() + 0.0);
    }
    std::sort(uvs.begin(), uvs.end());
    uvs.erase(std::unique(uvs.begin(), uvs.end()), uvs.end());
    m.uv_vertices += uvs.size();
    m.uv_inside += std::count_if(uvs.begin(), uvs.end(), [](const auto& p) {
      return p.first >= -tol && p.first <= 1 + tol && p.second >= -tol && p.second <= 1 + tol;
    });
  }
}

//! Whether the boundary of the searched triangles proves them free of overlaps (boundary_certificate.h): all
//! of one orientation, corners sharing a vertex where they share its index and exactly its UV, and failing
//! that, where they share a UV. Reads only the layout and the flags, so it runs beside the welding of the
//! other figures; a layout it cannot vouch for goes to the exact search.
bool boundary_proves_no_overlap(const UvLayoutView& layout, const std::vector<std::uint8_t>& flags) {
  std::vector<std::uint32_t> first_id(layout.positions.size(), kNone), next_id;  // per vertex: its UV ids
  std::vector<Eigen::Vector2d> uv;
  std::vector<Triangle> triangles;
  int orientation = 0;
  for (std::size_t t = 0; t < layout.triangles.size(); ++t) {
    if (!(flags[t] & kHasUv) || (flags[t] & kDegenerateUv)) continue;
    const int sign = metrics_detail::signed_uv_area(corners_uv(layout, t)) > 0 ? 1 : -1;
    if (orientation != 0 && sign != orientation) return false;
    orientation = sign;
    Triangle tri;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector2d& c = layout.corner_uv[3 * t + k];
      std::uint32_t id = first_id[layout.triangles[t][k]];
      while (id != kNone && uv[id] != c) id = next_id[id];
      if (id == kNone) {
        id = static_cast<std::uint32_t>(uv.size());
        uv.push_back(c);
        next_id.push_back(first_id[layout.triangles[t][k]]);
        first_id[layout.triangles[t][k]] = id;
      }
      tri[k] = id;
    }
    triangles.push_back(tri);
  }
  if (orientation == 0) return false;
  return metrics_detail::boundary_proves_no_overlap(triangles, uv, orientation > 0) ||
         metrics_detail::boundary_at_one_uv_proves_no_overlap(triangles, uv, orientation > 0);
}

//! Reads only the layout and the triangles' flags, so it can run beside the other figures.
Result<metrics_detail::OverlapSearchResult> count_overlaps(const UvLayoutView& layout,
                                                           const std::vector<std::uint8_t>& flags,
                                                           const MetricsOptions& options,
                                                           const RunContext& run) {
  if (boundary_proves_no_overlap(layout, flags)) return metrics_detail::OverlapSearchResult{};
  UNFOLD_RETURN_IF_ERROR(run.check());
  std::vector<UvCorners> tris;
  for (std::size_t t = 0; t < layout.triangles.size(); ++t)
    if ((flags[t] & kHasUv) && !(flags[t] & kDegenerateUv)) tris.push_back(corners_uv(layout, t));
  metrics_detail::OverlapSearchOptions search;
  search.max_tests = options.max_pair_tests;
  return metrics_detail::find_overlapping_pairs(tris, search, &run);
}

std::uint32_t qc_bin(double qc) {
  if (!std::isfinite(qc)) return kNone - 1;
  return static_cast<std::uint32_t>(std::max(0.0, std::floor(std::log(qc) / AtlasMetrics::kQcBinWidth)));
}

//! p95 = the smallest qc whose cumulative 3D area reaches 95 %; and the histogram combine_atlases merges.
void set_qc_quantiles(std::vector<std::pair<double, double>> qc_weights, double total, AtlasMetrics& m) {
  std::stable_sort(qc_weights.begin(), qc_weights.end(),
                   [](const auto& x, const auto& y) { return x.first < y.first; });
  double acc = 0;
  m.qc_p95 = qc_weights.back().first;
  for (const auto& [value, weight] : qc_weights) {
    acc += weight;
    if (acc >= 0.95 * total) {
      m.qc_p95 = value;
      break;
    }
  }
  for (const auto& [value, weight] : qc_weights) {
    const auto bin = qc_bin(value);
    if (!m.qc_histogram.empty() && m.qc_histogram.back().first == bin)
      m.qc_histogram.back().second += weight;
    else
      m.qc_histogram.emplace_back(bin, weight);
  }
}

//! Stretch, angle and area distortion over the included triangles, the UVs normalised to Σ|A2| = ΣA3.
void distortion_figures(const Analysis& an, AtlasMetrics& m) {
  double incl_a3 = 0, incl_a2 = 0;
  std::vector<std::pair<double, double>> qc_weights;
  for (std::size_t t = 0; t < an.flags.size(); ++t) {
    if (!(an.flags[t] & kIncluded)) continue;
    incl_a3 += an.a3[t];
    incl_a2 += std::abs(an.a2[t]);
    qc_weights.emplace_back(an.distortion[t].qc, an.a3[t]);
  }
  if (!(incl_a3 > 0 && incl_a2 > 0)) return;
  const double k = incl_a2 / incl_a3, ln_k = std::log(k);
  double l2 = 0, max_big = 0, abs_log = 0, outside = 0, qc = 0, qc_max = 0, angle = 0;
  for (std::size_t t = 0; t < an.flags.size(); ++t) {
    if (!(an.flags[t] & kIncluded)) continue;
    const auto& d = an.distortion[t];
    const double a3 = an.a3[t];
    l2 += 0.5 * (d.big + d.small) * a3;
    max_big = std::max(max_big, d.big);
    const double lr = std::log(std::abs(an.a2[t]) / a3) - ln_k;
    abs_log += std::abs(lr) * a3;
    if (lr < -std::numbers::ln2 || lr > std::numbers::ln2) outside += a3;
    qc += d.qc * a3;
    qc_max = std::max(qc_max, d.qc);
    angle += d.angle_error_deg * a3;
  }
  m.sum_a3_included = incl_a3;
  m.sum_l2sq_a3 = l2 * k;
  m.sum_qc_a3 = qc;
  m.sum_abslog_a3 = abs_log;
  m.sum_angle_a3 = angle;
  m.sum_outside_a3 = outside;
  m.stretch_l2 = std::sqrt(m.sum_l2sq_a3 / incl_a3);
  m.stretch_linf = std::sqrt(max_big * k);
  m.qc_mean = qc / incl_a3;
  m.qc_max = qc_max;
  m.angle_error_mean_deg = angle / incl_a3;
  m.area_distortion = abs_log / incl_a3;
  m.area_fraction_outside = outside / incl_a3;
  set_qc_quantiles(std::move(qc_weights), incl_a3, m);
}

//! Texel density: overall, per chart, and the area-weighted coefficient of variation over charts.
void density_figures(const std::vector<ChartSums>& charts, const MetricsOptions& options, AtlasMetrics& m) {
  const double r = options.resolution;
  double a2 = 0, a3 = 0;
  for (const auto& c : charts) {
    a2 += c.a2, a3 += c.a3;
    if (c.a3 <= 0) continue;
    const double d = std::sqrt(c.a2 / c.a3);
    m.sum_chart_w += c.a3, m.sum_chart_wd += c.a3 * d, m.sum_chart_wd2 += c.a3 * d * d;
  }
  m.texels_per_unit = a3 > 0 ? r * std::sqrt(a2 / a3) : 0.0;
  if (!(m.sum_chart_w > 0)) return;
  const double mean = m.sum_chart_wd / m.sum_chart_w;
  double var = 0;
  for (const auto& c : charts)
    if (c.a3 > 0) var += c.a3 * std::pow(std::sqrt(c.a2 / c.a3) - mean, 2);
  m.texel_density_cv = mean > 0 ? std::sqrt(var / m.sum_chart_w) / mean : 0.0;
}

//! The page of each chart: that of its first triangle (a packer puts a chart on one page).
std::vector<std::uint32_t> chart_pages(const UvLayoutView& layout, const Analysis& an) {
  std::vector<std::uint32_t> pages(an.charts, kNone);
  for (std::size_t t = 0; t < an.chart.size(); ++t)
    if (an.chart[t] != kNone && pages[an.chart[t]] == kNone) pages[an.chart[t]] = layout.page.empty() ? 0 : layout.page[t];
  for (auto& p : pages) p = p == kNone ? 0 : p;
  return pages;
}

bool rasterized(const MetricsOptions& options) {
  return options.raster && options.resolution <= kMaxRasterResolution;
}

//! `raster_steps`: the started raster, when rasterized(options); null otherwise.
Status packing_figures(const UvLayoutView& layout, const Analysis& an, const MetricsOptions& options,
                       metrics_detail::PageRaster* raster_steps, AtlasMetrics& m, const RunContext& run) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  m.coverage = nan, m.gutter_texels = nan;
  for (std::size_t t = 0; t < an.chart.size() && !layout.page.empty(); ++t)
    if (an.chart[t] != kNone) m.pages = std::max(m.pages, layout.page[t] + 1);
  if (!raster_steps) return {};
  auto raster = raster_steps->finish(run);
  if (!raster) return std::unexpected(raster.error());
  m.pages = raster->pages;
  m.covered_texels = raster->covered;
  m.coverage = static_cast<double>(raster->covered) /
               (static_cast<double>(raster->pages) * options.resolution * options.resolution);
  m.gutter_texels = raster->gutter;
  m.gutter_capped = raster->capped;
  return {};
}

ChartMetrics chart_figures(const ChartSums& c, double resolution) {
  ChartMetrics out;
  out.triangles = c.triangles;
  out.area_3d = c.a3;
  out.area_uv = c.a2;
  out.flipped = c.flipped;
  out.texel_density = c.a3 > 0 ? resolution * std::sqrt(c.a2 / c.a3) : 0.0;
  if (c.incl_a3 > 0 && c.incl_a2 > 0) {
    const double k = c.incl_a2 / c.incl_a3;
    out.stretch_l2 = std::sqrt(k * c.l2 / c.incl_a3);
    out.stretch_linf = std::sqrt(k * c.max_big);
    out.qc_mean = c.qc / c.incl_a3;
  }
  return out;
}

void count_triangles(const Analysis& an, AtlasMetrics& m) {
  m.triangles = an.flags.size();
  for (std::size_t t = 0; t < an.flags.size(); ++t) {
    if (an.flags[t] & kZero3d) ++m.zero_area_3d;
    if (an.flags[t] & kDegenerateUv) ++m.degenerate_uv;
    if (an.flags[t] & kHasUv) m.sum_a3_uv += an.a3[t];
  }
  m.area_3d = an.sum_a3;
  m.uv_area = an.sum_a2;
  m.charts = an.charts;
}

//! The figures that need the welded corners and the chart labels: charts, seams, density, packing. The
//! raster (when given) starts as soon as the labels are known: the other threads rasterize while this one
//! sums the charts and measures the seams (on 1.4M triangles, a third of a second).
Status chart_level_figures(const UvLayoutView& layout, Analysis& an, const MetricsOptions& options,
                           metrics_detail::PageRaster* raster, AtlasMetrics& m, const RunContext& run) {
  weld_positions(layout, an);
  IndexGroups by_position = corners_by_position(layout, an);
  weld_corners(layout, by_position, an);
  UNFOLD_RETURN_IF_ERROR(run.check());
  UNFOLD_RETURN_IF_ERROR(label_charts(layout, by_position, an, run));
  if (raster) raster->start(an.chart);
  count_triangles(an, m);
  const auto charts = chart_sums(an);
  for (const auto& c : charts) m.flipped += c.flipped;
  m.seam_length = seam_length(layout, by_position, an);
  by_position = {};
  m.seam_normalized = m.sum_a3_uv > 0 ? m.seam_length / std::sqrt(m.sum_a3_uv) : 0.0;
  UNFOLD_RETURN_IF_ERROR(run.check());
  density_figures(charts, options, m);
  if (options.per_chart) {
    const auto pages = chart_pages(layout, an);
    for (std::size_t c = 0; c < charts.size(); ++c) {
      m.chart_metrics.push_back(chart_figures(charts[c], options.resolution));
      m.chart_metrics.back().page = pages[c];
    }
  }
  return {};
}

//! One of the three groups of figures that read only the triangles' analysis (see measure_atlas).
Status figures_task(std::size_t task, const UvLayoutView& layout, Analysis& an, const MetricsOptions& options,
                    metrics_detail::PageRaster* raster, AtlasMetrics& m,
                    metrics_detail::OverlapSearchResult& overlaps, const RunContext& run) {
  if (task == 0) return chart_level_figures(layout, an, options, raster, m, run);
  if (task == 2) {
    count_uv_vertices(layout, an, m);
    distortion_figures(an, m);
    return {};
  }
  if (!options.overlaps) return {};
  auto found = count_overlaps(layout, an.flags, options, run);
  if (!found) return std::unexpected(found.error());
  overlaps = *found;
  return {};
}

// Runs `task` and turns an escaping exception (out of memory) into an Error: executor tasks must not throw.
Status guarded(const std::function<Status()>& task) {
  try {
    return task();
  } catch (const std::exception& e) {
    return fail(Errc::internal, std::string("metrics: ") + e.what());
  }
}

}  // namespace

Result<AtlasMetrics> measure_atlas(const UvLayoutView& layout, const MetricsOptions& options,
                                   RunContext& run) {
  UNFOLD_RETURN_IF_ERROR(validate(layout));
  if (options.resolution < 1) return fail(Errc::invalid_argument, "metrics: resolution must be positive");
  Analysis an;
  UNFOLD_RETURN_IF_ERROR(analyse_triangles(layout, an, run));

  // Three groups of figures that read only the triangles' analysis run as tasks (the overlap search alone was
  // a third of the metrics' time on 1.4M triangles). Each writes its own fields of `m` (the chart-level task
  // also the welding and labels of `an`, which the others do not read), so nothing depends on the executor.
  AtlasMetrics m;
  m.resolution = options.resolution;
  metrics_detail::OverlapSearchResult overlaps;
  // The page raster (coverage, gutter) needs the chart labels; the chart-level task starts it, and each task
  // then helps with its bands of rows: the raster was most of a small mesh's metrics (10 of 15 ms on a
  // 9k-triangle torus), and it no longer waits for the other tasks nor they for it.
  std::optional<metrics_detail::PageRaster> raster;
  if (rasterized(options)) raster.emplace(layout, options.resolution);
  // A thread takes the figure tasks left before it helps: on two threads, a task left to whichever thread
  // finishes first would otherwise wait for the whole raster, and the figures for it. A thread with no task
  // left waits for the labels: the thread that took the chart-level task (the first one taken) is on its way
  // to starting the raster or abandoning it. On 1.4M triangles the labels came a second after the other
  // tasks, and the raster ran on one thread when its helpers had given up waiting after 20 ms.
  constexpr std::size_t kTasks = 3;
  Status status[kTasks];
  std::atomic<std::size_t> next_task{0};
  const RunContext quiet = run.without_progress();
  metrics_detail::PageRaster* const raster_steps = raster ? &*raster : nullptr;
  run.executor().parallel_for(kTasks, [&](std::size_t) {
    bool ok = true;
    for (std::size_t task; (task = next_task.fetch_add(1)) < kTasks;) {
      status[task] =
          guarded([&] { return figures_task(task, layout, an, options, raster_steps, m, overlaps, quiet); });
      if (raster && task == 0 && !status[0]) raster->abandon();
      ok = ok && status[task];
    }
    if (raster && ok) raster->help(quiet, /*wait=*/true);
  });
  for (const Status& s : status) UNFOLD_RETURN_IF_ERROR(s);
  UNFOLD_RETURN_IF_ERROR(packing_figures(layout, an, options, raster_steps, m, quiet));
  m.fraction_inside = m.uv_vertices ? static_cast<double>(m.uv_inside) / m.uv_vertices : 1.0;
  m.packing_efficiency = m.uv_vertices && m.uv_inside == m.uv_vertices ? m.uv_area : 0.0;
  m.overlapping_pairs = overlaps.pairs;
  m.overlaps_truncated = overlaps.truncated;
  return m;
}

}  // namespace unfold
