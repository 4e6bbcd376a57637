#pragma once
// Invariants every segmentation result must satisfy, shared by the segment test files.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <numbers>
#include <set>
#include <utility>

#include "mesh/topology.h"
#include "segment/segment.h"

namespace unfold::segtest {

inline Topology build(const TriangleMesh& mesh) {
  RunContext run;
  auto topo = build_topology(mesh, run);
  EXPECT_TRUE(topo.has_value()) << (topo ? "" : topo.error().message);
  return topo ? std::move(*topo) : Topology{};
}

//! V - E + F of a chart's own triangles (1 for a disc).
inline int euler_characteristic(const Chart& chart) {
  std::set<std::pair<VertexIndex, VertexIndex>> edges;
  for (const Triangle& t : chart.triangles)
    for (int k = 0; k < 3; ++k) edges.insert(std::minmax(t[k], t[(k + 1) % 3]));
  return static_cast<int>(chart.positions.size()) - static_cast<int>(edges.size()) +
         static_cast<int>(chart.triangles.size());
}

//! Every non-degenerate face in exactly one chart, degenerate faces in none, charts sorted by smallest face,
//! every chart a disc (a chart with a cut in Atlas::cuts: a disc once cut).
inline void expect_valid_atlas(const Topology& topo, const Atlas& atlas) {
  std::vector<int> count(topo.faces.size(), 0);
  FaceIndex previous_first = 0;
  for (std::size_t c = 0; c < atlas.charts.size(); ++c) {
    const auto& chart = atlas.charts[c];
    ASSERT_FALSE(chart.empty()) << "chart " << c;
    const FaceIndex first = *std::min_element(chart.begin(), chart.end());
    if (c > 0) {
      EXPECT_LT(previous_first, first) << "charts out of order at " << c;
    }
    previous_first = first;
    for (FaceIndex f : chart) {
      ASSERT_LT(f, topo.faces.size());
      ++count[f];
    }
    const bool has_cut = !atlas.cuts.empty() && !atlas.cuts[c].empty();
    if (has_cut) {
      EXPECT_EQ(euler_characteristic(make_chart(topo, chart, atlas.cuts[c])), 1)
          << "chart " << c << " of " << chart.size() << " faces is not a disc after its cut";
    } else {
      EXPECT_TRUE(is_disc(topo, chart)) << "chart " << c << " of " << chart.size() << " faces is not a disc";
    }
  }
  if (!atlas.cuts.empty()) {
    EXPECT_EQ(atlas.cuts.size(), atlas.charts.size());
  }
  for (FaceIndex f = 0; f < topo.faces.size(); ++f)
    EXPECT_EQ(count[f], topo.degenerate[f] ? 0 : 1) << "face " << f;
}

//! No two faces of one chart are linked across an edge sharper than hard_angle (hard edges are seams).
inline void expect_hard_edges_are_seams(const Topology& topo, const Atlas& atlas, double hard_angle) {
  std::vector<std::size_t> chart_of(topo.faces.size(), SIZE_MAX);
  for (std::size_t c = 0; c < atlas.charts.size(); ++c)
    for (FaceIndex f : atlas.charts[c]) chart_of[f] = c;
  const double cos_hard = std::cos(hard_angle * std::numbers::pi / 180.0);
  for (FaceIndex f = 0; f < topo.faces.size(); ++f)
    for (FaceIndex g : topo.neighbor[f])
      if (g != kNone && chart_of[f] != SIZE_MAX && chart_of[f] == chart_of[g]) {
        EXPECT_GE(topo.normals[f].dot(topo.normals[g]), cos_hard) << "faces " << f << " and " << g;
      }
}

inline Atlas segment_ok(const Topology& topo, const SegmentOptions& options = {}) {
  RunContext run;
  auto atlas = segment(topo, options, run);
  EXPECT_TRUE(atlas.has_value()) << (atlas ? "" : atlas.error().message);
  return atlas ? std::move(*atlas) : Atlas{};
}

//! A deterministic tangle: triangles over a small vertex set chosen by an LCG, so that edges and vertices are
//! shared by many faces in every way (non-manifold, inconsistent, duplicated).
inline TriangleMesh tangle(int vertices, int triangles, std::uint32_t seed) {
  TriangleMesh mesh;
  std::uint32_t state = seed;
  auto next = [&] { return state = state * 1664525u + 1013904223u; };
  for (int v = 0; v < vertices; ++v)
    mesh.positions.push_back(
        {(next() >> 8) / 16777216.0, (next() >> 8) / 16777216.0, (next() >> 8) / 16777216.0});
  while (int(mesh.triangles.size()) < triangles) {
    Triangle t = {next() % vertices, next() % vertices, next() % vertices};
    if (t[0] != t[1] && t[1] != t[2] && t[2] != t[0]) mesh.triangles.push_back(t);
  }
  return mesh;
}

}  // namespace unfold::segtest
