// The disc meshes of the corpus flattened whole (one chart, no segmentation, no gate) by every method of this
// family, judged by the pipeline's own chart gate: tutte and floater never flip or overlap; scp stays within
// 2 % of LSCM's qc mean. Prints each method's figures for comparison.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "io/scene.h"
#include "mesh/topology.h"
#include "metrics/metrics.h"
#include "param/param.h"
#include "support/corpus.h"
#include "unfold_test_meshes.h"

namespace unfold {
namespace {

Chart whole_chart(const std::string& rel) {
  const std::vector<std::uint8_t> bytes = corpus::read(rel);
  auto scene = read_scene(bytes, {});
  EXPECT_TRUE(scene) << (scene ? "" : scene.error().message);
  if (!scene) return {};
  RunContext run;
  auto topology = build_topology(scene->primitives.at(0).mesh_data, run);
  EXPECT_TRUE(topology);
  if (!topology) return {};
  Chart chart;
  chart.positions = topology->positions;
  for (FaceIndex f = 0; f < topology->faces.size(); ++f)
    if (!topology->degenerate[f]) chart.triangles.push_back(topology->faces[f]);
  return chart;
}

void judge_all(const std::string& name, const Chart& chart) {
  RunContext run;
  double lscm_qc = 0.0;
  for (const char* method : {"lscm", "tutte", "floater", "harmonic", "scp"}) {
    auto options = method_from_name(method);
    ASSERT_TRUE(options);
    auto uv = parameterize(chart, *options, run);
    ASSERT_TRUE(uv) << method << ": " << uv.error().message;
    const ChartGate gate = check_chart(chart.positions, chart.triangles, uv->uv);
    std::printf(
        "%-22s %-8s flips %llu degenerate %llu overlap %d L2 %.4f qc %.4f (iterations %d, residual %.2g)\n",
        name.c_str(), method, static_cast<unsigned long long>(gate.flipped),
        static_cast<unsigned long long>(gate.degenerate), gate.self_overlap ? 1 : 0, gate.stretch_l2,
        gate.qc_mean, uv->iterations, uv->residual);
    const std::string m = method;
    if (m == "lscm") lscm_qc = gate.qc_mean;
    if (m == "tutte" || m == "floater") {
      EXPECT_EQ(test_meshes::count_flipped(chart, uv->uv), 0) << name << " " << m;
      EXPECT_FALSE(gate.self_overlap) << name << " " << m;
    }
    if (m == "scp") {
      EXPECT_LT(gate.qc_mean, 1.02 * lscm_qc) << name;
    }
  }
}

TEST(FamilyCorpus, OpenSpotHead) {
  UNFOLD_REQUIRE_CORPUS_FILE("scans/spot_head_open.glb");
  judge_all("spot_head_open", whole_chart("scans/spot_head_open.glb"));
}

TEST(FamilyCorpus, Grid64k) {
  UNFOLD_REQUIRE_CORPUS_FILE("synthetic/indices_u16.glb");
  judge_all("indices_u16", whole_chart("synthetic/indices_u16.glb"));
}

TEST(FamilyCorpus, SpikyDisc) {
  judge_all("spiky_disc(60,7,0.5)", test_meshes::to_chart(test_meshes::spiky_disc(60, 7, 0.5)));
}

}  // namespace
}  // namespace unfold
