#pragma once
//! Small UV layouts with known answers for the metrics tests.

#include <vector>

#include "metrics/metrics.h"
#include "support/fixtures.h"

namespace unfold::test_layouts {

//! A layout whose corner UVs are uv(position) of each corner.
template <class Fn>
UvLayout mapped(const TriangleMesh& mesh, Fn uv) {
  UvLayout out{mesh.positions, mesh.triangles, {}};
  for (const auto& t : mesh.triangles)
    for (auto v : t) out.corner_uv.push_back(uv(mesh.positions[v]));
  return out;
}

//! Appends `b` to `a` with its own vertices (no shared position indices).
inline UvLayout concat(UvLayout a, const UvLayout& b) {
  const auto base = static_cast<VertexIndex>(a.positions.size());
  a.positions.insert(a.positions.end(), b.positions.begin(), b.positions.end());
  for (auto t : b.triangles) a.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
  a.corner_uv.insert(a.corner_uv.end(), b.corner_uv.begin(), b.corner_uv.end());
  return a;
}

inline UvLayout single_triangle(Eigen::Vector2d a, Eigen::Vector2d b, Eigen::Vector2d c) {
  return {{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1, 2}}, {a, b, c}};
}

}  // namespace unfold::test_layouts
