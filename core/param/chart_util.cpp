#include "param/chart_util.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <string>

#include "common/bucket_sort.h"

namespace unfold::param_detail {
namespace {

std::unexpected<Error> not_a_disc(std::string_view method, const std::string& why) {
  return fail(Errc::unprocessable, std::string(method) + ": the chart is not a disc (" + why + ")");
}

//! Union-find root with path halving.
std::uint32_t find_root(std::vector<std::uint32_t>& parent, std::uint32_t v) {
  while (parent[v] != v) v = parent[v] = parent[parent[v]];
  return v;
}

bool is_connected(const Chart& chart, const std::vector<char>& used) {
  std::vector<std::uint32_t> parent(chart.positions.size());
  std::iota(parent.begin(), parent.end(), 0u);
  for (const Triangle& t : chart.triangles)
    for (int k = 1; k < 3; ++k) {
      const std::uint32_t a = find_root(parent, t[0]), b = find_root(parent, t[k]);
      if (a != b) parent[std::max(a, b)] = std::min(a, b);
    }
  std::uint32_t root = kNone;
  for (VertexIndex v = 0; v < used.size(); ++v) {
    if (!used[v]) continue;
    const std::uint32_t r = find_root(parent, v);
    if (root == kNone)
      root = r;
    else if (r != root)
      return false;
  }
  return true;
}

}  // namespace

Status check_chart_input(const Chart& chart, std::string_view method) {
  const std::string name(method);
  if (chart.triangles.empty()) return fail(Errc::invalid_argument, name + ": the chart has no triangles");
  const std::size_t n = chart.positions.size();
  for (const Triangle& t : chart.triangles)
    for (VertexIndex v : t)
      if (v >= n) return fail(Errc::invalid_argument, name + ": a triangle index is out of range");
  for (const Eigen::Vector3d& p : chart.positions)
    if (!p.allFinite()) return fail(Errc::unprocessable, name + ": the chart has a non-finite position");
  return {};
}

std::vector<char> used_vertices(const Chart& chart) {
  std::vector<char> used(chart.positions.size(), 0);
  for (const Triangle& t : chart.triangles) used[t[0]] = used[t[1]] = used[t[2]] = 1;
  return used;
}

Result<std::vector<VertexIndex>> disc_boundary_loop(const Chart& chart, std::string_view method) {
  const std::size_t n = chart.positions.size();
  for (const Triangle& t : chart.triangles)
    for (int k = 0; k < 3; ++k) {
      if (t[k] >= n)
        return fail(Errc::invalid_argument, std::string(method) + ": a triangle index is out of range");
      if (t[k] == t[(k + 1) % 3]) return not_a_disc(method, "a triangle repeats a vertex");
    }
  // Half-edge h runs along triangle h / 3 from its corner h % 3. Grouped by their first vertex, each group
  // sorted by the second: the order of a sort of (from, to) keys at linear cost, and a twin is looked up
  // among a vertex's few.
  const IndexGroups by_first = group_indices(3 * chart.triangles.size(), n, [&](std::size_t h) {
    return std::size_t{chart.triangles[h / 3][h % 3]};
  });
  const std::vector<std::uint32_t>& first = by_first.start;
  std::vector<VertexIndex> to(by_first.items.size());
  for (std::size_t i = 0; i < to.size(); ++i) {
    const std::uint32_t h = by_first.items[i];
    to[i] = chart.triangles[h / 3][(h % 3 + 1) % 3];
  }
  for (std::size_t v = 0; v < n; ++v) {
    const auto begin = to.begin() + first[v], end = to.begin() + first[v + 1];
    std::sort(begin, end);
    if (std::adjacent_find(begin, end) != end)
      return not_a_disc(method, "a non-manifold or inconsistently oriented edge");
  }
  const auto has_half_edge = [&](VertexIndex from, VertexIndex target) {
    return std::binary_search(to.begin() + first[from], to.begin() + first[from + 1], target);
  };

  // Boundary half-edges have no twin; each boundary vertex must start exactly one of them.
  std::vector<VertexIndex> next(n, kNone);
  std::size_t boundary_edges = 0;
  VertexIndex start = kNone;
  for (VertexIndex from = 0; from < n; ++from)
    for (std::uint32_t i = first[from]; i < first[from + 1]; ++i) {
      if (has_half_edge(to[i], from)) continue;
      if (next[from] != kNone) return not_a_disc(method, "a pinched boundary vertex");
      next[from] = to[i];
      ++boundary_edges;
      start = std::min(start, from);
    }
  if (boundary_edges == 0) return not_a_disc(method, "it is closed: no boundary");

  std::vector<VertexIndex> loop;
  for (VertexIndex v = start; loop.size() <= boundary_edges;) {
    loop.push_back(v);
    v = next[v];
    if (v == kNone) return not_a_disc(method, "a broken boundary");
    if (v == start) break;
  }
  if (loop.size() != boundary_edges) return not_a_disc(method, "more than one boundary loop");

  const std::vector<char> used = used_vertices(chart);
  const auto vertices = static_cast<long long>(std::count(used.begin(), used.end(), 1));
  const auto edges = static_cast<long long>((to.size() + boundary_edges) / 2);
  const long long euler = vertices - edges + static_cast<long long>(chart.triangles.size());
  if (!is_connected(chart, used)) return not_a_disc(method, "several connected components");
  if (euler != 1) return not_a_disc(method, "Euler characteristic " + std::to_string(euler) + ", expected 1");
  return loop;
}

ChartUv place_single_triangle(const Chart& chart) {
  ChartUv out;
  const Triangle& t = chart.triangles.front();
  out.uv.assign(chart.positions.size(), Eigen::Vector2d::Zero());
  int base = 0;
  double longest = -1.0;
  for (int k = 0; k < 3; ++k) {
    const double len = (chart.positions[t[(k + 1) % 3]] - chart.positions[t[k]]).norm();
    if (len > longest) longest = len, base = k;
  }
  const VertexIndex a = t[base], b = t[(base + 1) % 3], c = t[(base + 2) % 3];
  if (longest > 0.0) {
    const Eigen::Vector3d e = (chart.positions[b] - chart.positions[a]) / longest;
    const Eigen::Vector3d f = chart.positions[c] - chart.positions[a];
    out.uv[b] = Eigen::Vector2d(longest, 0.0);
    out.uv[c] = Eigen::Vector2d(f.dot(e), f.cross(e).norm());
  }
  out.iterations = 1;
  return out;
}

void normalize_area(const Chart& chart, std::vector<Eigen::Vector2d>& uv) {
  double area2 = 0.0, area3 = 0.0;
  for (const Triangle& t : chart.triangles) {
    area2 += 0.5 * std::abs(twice_signed_uv_area(uv, t));
    area3 += 0.5 * (chart.positions[t[1]] - chart.positions[t[0]])
                       .cross(chart.positions[t[2]] - chart.positions[t[0]])
                       .norm();
  }
  if (!(area2 > 0.0) || !(area3 > 0.0)) return;
  const double k = std::sqrt(area3 / area2);
  for (Eigen::Vector2d& p : uv) p *= k;
}

double twice_signed_uv_area(const std::vector<Eigen::Vector2d>& uv, const Triangle& t) {
  const Eigen::Vector2d a = uv[t[1]] - uv[t[0]], b = uv[t[2]] - uv[t[0]];
  return a.x() * b.y() - a.y() * b.x();
}

}  // namespace unfold::param_detail
