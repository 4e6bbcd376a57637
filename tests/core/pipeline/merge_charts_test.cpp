// Small flattened charts merged into a neighbour: a crumb on a flat grid merges and the result passes the gate;
// crumbs that share little boundary or are too big stay; charts across hard edges (a cube's faces) never merge
// unless the hard angle allows it; the output is the same for the same input and for any thread count; on a
// corpus scan crumbs merge with no flip or overlap.
#include "pipeline/merge_charts.h"

#include <algorithm>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "metrics/metrics.h"
#include <nlohmann/json.hpp>

#include "pipeline/pipeline.h"
#include "pool/thread_pool.h"
#include "segment/segment.h"
#include "support/corpus.h"
#include "support/fixtures.h"

namespace unfold {
namespace {

Topology topology_of(const TriangleMesh& mesh) {
  RunContext run;
  auto topology = build_topology(mesh, run);
  EXPECT_TRUE(topology);
  return std::move(*topology);
}

FlatChart flatten(const Topology& topology, std::vector<FaceIndex> faces) {
  std::sort(faces.begin(), faces.end());
  RunContext run;
  Chart chart = make_chart(topology, faces);
  auto uv = parameterize(chart, LscmOptions{}, run);
  EXPECT_TRUE(uv);
  return {std::move(chart), std::move(*uv)};
}

MergeOptions lscm_merge(double small_fraction) {
  MergeOptions options;
  options.method = LscmOptions{};
  options.small_fraction = small_fraction;
  return options;
}

std::size_t total_faces(const std::vector<FlatChart>& charts) {
  std::set<FaceIndex> faces;
  std::size_t count = 0;
  for (const FlatChart& flat : charts) {
    count += flat.chart.to_mesh_face.size();
    faces.insert(flat.chart.to_mesh_face.begin(), flat.chart.to_mesh_face.end());
  }
  EXPECT_EQ(faces.size(), count) << "a face in two charts";
  return faces.size();
}

// A 10 x 10 grid split into a 2 x 2-cell crumb (8 triangles) and the rest, both discs: the crumb in the
// middle of the lower side (3/4 of its boundary shared) or in the corner (1/2 shared).
std::vector<FlatChart> grid_with_crumb(const Topology& topology, bool corner = false) {
  std::vector<FaceIndex> crumb, rest;
  for (FaceIndex f = 0; f < topology.faces.size(); ++f) {
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (VertexIndex v : topology.faces[f]) centroid += topology.positions[v] / 3.0;
    const double x0 = corner ? 0.0 : 0.4;
    const bool in_crumb = centroid.x() > x0 && centroid.x() < x0 + 0.2 && centroid.y() < 0.2;
    (in_crumb ? crumb : rest).push_back(f);
  }
  EXPECT_EQ(crumb.size(), 8u);
  return {flatten(topology, rest), flatten(topology, crumb)};
}

TEST(MergeCharts, CrumbOnFlatGridMergesWithoutFlipsOrOverlaps) {
  const Topology topology = topology_of(fixtures::grid_plane(10, 10));
  RunContext run;
  auto merged = merge_small_charts(topology, grid_with_crumb(topology), lscm_merge(0.05), run);
  ASSERT_TRUE(merged) << merged.error().message;
  EXPECT_EQ(merged->merged, 1u);
  ASSERT_EQ(merged->charts.size(), 1u);
  EXPECT_EQ(total_faces(merged->charts), topology.faces.size());
  const FlatChart& flat = merged->charts.front();
  const ChartGate gate = check_chart(flat.chart.positions, flat.chart.triangles, flat.uv.uv);
  EXPECT_EQ(gate.flipped, 0u);
  EXPECT_EQ(gate.degenerate, 0u);
  EXPECT_FALSE(gate.self_overlap);
  EXPECT_NEAR(gate.stretch_l2, 1.0, 1e-6);  // a flat grid unfolds isometrically
}

TEST(MergeCharts, ChartsAboveTheSmallAreaStayApart) {
  const Topology topology = topology_of(fixtures::grid_plane(10, 10));
  RunContext run;
  auto merged = merge_small_charts(topology, grid_with_crumb(topology), lscm_merge(0.01), run);  // crumb: 4%
  ASSERT_TRUE(merged);
  EXPECT_EQ(merged->merged, 0u);
  EXPECT_EQ(merged->charts.size(), 2u);
}

// Every chart small and every neighbour eligible by shared boundary, so that only the hard edges decide.
MergeOptions any_neighbour() {
  MergeOptions options = lscm_merge(1.0);
  options.min_shared = 0.0;
  return options;
}

TEST(MergeCharts, NeighbourTooBigStaysApart) {
  const Topology topology = topology_of(fixtures::grid_plane(10, 10));
  MergeOptions options = lscm_merge(0.05);
  options.max_extra_faces = 0;  // the union may have 4 x 8 faces, the rest has 192
  RunContext run;
  auto kept = merge_small_charts(topology, grid_with_crumb(topology), options, run);
  ASSERT_TRUE(kept);
  EXPECT_EQ(kept->merged, 0u);
  options.max_extra_faces = 192;
  auto merged = merge_small_charts(topology, grid_with_crumb(topology), options, run);
  ASSERT_TRUE(merged);
  EXPECT_EQ(merged->merged, 1u);
}

TEST(MergeCharts, CrumbSharingLittleBoundaryStaysApart) {
  const Topology topology = topology_of(fixtures::grid_plane(10, 10));
  RunContext run;
  MergeOptions options = lscm_merge(0.05);
  options.min_shared = 0.55;
  auto kept = merge_small_charts(topology, grid_with_crumb(topology, true), options, run);
  ASSERT_TRUE(kept);
  EXPECT_EQ(kept->merged, 0u);  // half its boundary shared, below min_shared 0.55
  options.min_shared = 0.5;
  auto merged = merge_small_charts(topology, grid_with_crumb(topology, true), options, run);
  ASSERT_TRUE(merged);
  EXPECT_EQ(merged->merged, 1u);
}

// One chart per cube face (grouped by normal), each a 3 x 3 grid.
std::vector<FlatChart> cube_faces(const Topology& topology) {
  std::vector<std::vector<FaceIndex>> sides(6);
  for (FaceIndex f = 0; f < topology.faces.size(); ++f) {
    const Eigen::Vector3d& n = topology.normals[f];
    int axis = 0;
    n.cwiseAbs().maxCoeff(&axis);
    sides[2 * axis + (n[axis] > 0)].push_back(f);
  }
  std::vector<FlatChart> charts;
  for (auto& side : sides) charts.push_back(flatten(topology, side));
  return charts;
}

TEST(MergeCharts, NeverAcrossAHardEdge) {
  const Topology topology = topology_of(fixtures::cube(3));
  RunContext run;
  auto merged = merge_small_charts(topology, cube_faces(topology), any_neighbour(), run);
  ASSERT_TRUE(merged);
  EXPECT_EQ(merged->merged, 0u);
  EXPECT_EQ(merged->charts.size(), 6u);
  // The control: with no edge hard, the same charts do merge (two cube faces unfold flat as an L).
  MergeOptions soft = any_neighbour();
  soft.hard_angle = 180.0;
  auto merged_soft = merge_small_charts(topology, cube_faces(topology), soft, run);
  ASSERT_TRUE(merged_soft);
  EXPECT_GT(merged_soft->merged, 0u);
  EXPECT_EQ(total_faces(merged_soft->charts), topology.faces.size());
  for (const FlatChart& flat : merged_soft->charts)
    EXPECT_TRUE(check_chart(flat.chart.positions, flat.chart.triangles, flat.uv.uv).passed());
}

bool same_charts(const std::vector<FlatChart>& a, const std::vector<FlatChart>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a[i].chart.to_mesh_face != b[i].chart.to_mesh_face || a[i].uv.uv != b[i].uv.uv) return false;
  return true;
}

TEST(MergeCharts, SameInputSameOutput) {
  const Topology topology = topology_of(fixtures::cube(3));
  MergeOptions soft = any_neighbour();
  soft.hard_angle = 180.0;
  RunContext run;
  auto first = merge_small_charts(topology, cube_faces(topology), soft, run);
  auto second = merge_small_charts(topology, cube_faces(topology), soft, run);
  ASSERT_TRUE(first && second);
  EXPECT_TRUE(same_charts(first->charts, second->charts));
}

// Pairs of a round are unfolded concurrently: the soft cube's six small charts merge in rounds of disjoint
// pairs, and the result is the same with no executor and with pools of 2 and 4 threads.
TEST(MergeCharts, SameForAnyThreadCount) {
  const Topology topology = topology_of(fixtures::cube(3));
  MergeOptions soft = any_neighbour();
  soft.hard_angle = 180.0;
  RunContext serial_run;
  auto serial = merge_small_charts(topology, cube_faces(topology), soft, serial_run);
  ASSERT_TRUE(serial);
  EXPECT_GE(serial->merged, 3u);
  for (std::size_t threads : {2u, 4u}) {
    ThreadPool pool(threads);
    RunContext run;
    run.set_executor(&pool);
    auto parallel = merge_small_charts(topology, cube_faces(topology), soft, run);
    ASSERT_TRUE(parallel);
    EXPECT_EQ(parallel->merged, serial->merged) << threads << " threads";
    EXPECT_TRUE(same_charts(parallel->charts, serial->charts)) << threads << " threads";
  }
}

nlohmann::json metrics_of(const std::string& rel, bool merge) {
  auto bytes = corpus::read(rel);
  JobRequest request{bytes, {}, {}};
  request.options.gate.merge_charts = merge;
  RunContext run;
  auto result = run_job(request, run);
  EXPECT_TRUE(result) << rel << ": " << (result ? "" : result.error().message);
  return result ? result->metrics : nlohmann::json::object();
}

// On a scan whose segmentation leaves crumbs inside bigger charts: some merge, the output has fewer charts,
// still no flip or overlap; with the option off nothing merges.
TEST(MergeCharts, ArmadilloCrumbsMergeWithoutFlipsOrOverlaps) {
  const std::string rel = "scans/armadillo.glb";
  UNFOLD_REQUIRE_CORPUS_FILE(rel);
  const nlohmann::json on = metrics_of(rel, true), off = metrics_of(rel, false);
  ASSERT_TRUE(on.contains("quality_gate") && off.contains("quality_gate"));
  EXPECT_GT(on["quality_gate"]["merged"].get<int>(), 0);
  EXPECT_EQ(off["quality_gate"]["merged"].get<int>(), 0);
  EXPECT_LT(on["quality_gate"]["charts_final"].get<int>(), off["quality_gate"]["charts_final"].get<int>());
  EXPECT_EQ(on["summary"]["flipped"].get<int>(), 0);
  EXPECT_EQ(on["summary"]["overlapping_pairs"].get<int>(), 0);
}

}  // namespace
}  // namespace unfold
