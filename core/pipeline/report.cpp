#include "pipeline/report.h"

#include <algorithm>

#include "metrics/metrics_json.h"

namespace unfold {
namespace {

using nlohmann::json;

json repairs_json(std::span<const PrimitiveReport> primitives) {
  TopologyRepairs sum;
  for (const auto& p : primitives) {
    sum.welded_vertices += p.repairs.welded_vertices;
    sum.degenerate_faces += p.repairs.degenerate_faces;
    sum.nonmanifold_edges += p.repairs.nonmanifold_edges;
    sum.inconsistent_edges += p.repairs.inconsistent_edges;
  }
  return {{"welded_vertices", sum.welded_vertices},
          {"degenerate_faces", sum.degenerate_faces},
          {"nonmanifold_edges", sum.nonmanifold_edges},
          {"inconsistent_edges", sum.inconsistent_edges}};
}

json gate_json(std::span<const PrimitiveReport> primitives) {
  GateReport sum;
  for (const auto& p : primitives) {
    sum.charts_segmented += p.gate.charts_segmented;
    sum.charts_final += p.gate.charts_final;
    sum.split_flipped += p.gate.split_flipped;
    sum.split_overlap += p.gate.split_overlap;
    sum.split_stretch += p.gate.split_stretch;
    sum.split_failed += p.gate.split_failed;
    sum.split_long += p.gate.split_long;
    sum.merged += p.gate.merged;
    sum.fallback_slim += p.gate.fallback_slim;
    sum.fallback_lscm += p.gate.fallback_lscm;
    sum.planar += p.gate.planar;
    sum.halved += p.gate.halved;
    sum.polish_shortened += p.gate.polish_shortened;
    sum.cones += p.gate.cones;
    sum.flat_joined += p.gate.flat_joined;
    sum.forced_seams.uv0 += p.gate.forced_seams.uv0;
    sum.forced_seams.normals += p.gate.forced_seams.normals;
    sum.solver_iterations += p.gate.solver_iterations;
    sum.solver_iterations_max = std::max(sum.solver_iterations_max, p.gate.solver_iterations_max);
    sum.solver_residual_max = std::max(sum.solver_residual_max, p.gate.solver_residual_max);
  }
  return {{"charts_segmented", sum.charts_segmented},
          {"charts_final", sum.charts_final},
          {"split_flipped", sum.split_flipped},
          {"split_overlap", sum.split_overlap},
          {"split_stretch", sum.split_stretch},
          {"split_failed", sum.split_failed},
          {"split_long", sum.split_long},
          {"merged", sum.merged},
          {"fallback_slim", sum.fallback_slim},
          {"fallback_lscm", sum.fallback_lscm},
          {"planar", sum.planar},
          {"halved", sum.halved},
          {"polish_shortened", sum.polish_shortened},
          {"cones", sum.cones},
          {"flat_joined", sum.flat_joined},
          {"forced_seams", {{"uv0", sum.forced_seams.uv0}, {"normals", sum.forced_seams.normals}}},
          {"solver_iterations", sum.solver_iterations},
          {"solver_iterations_max", sum.solver_iterations_max},
          {"solver_residual_max", sum.solver_residual_max}};
}

json timings_json(const StageTimes& times, double total_seconds) {
  return {{"import", times.import}, {"segment", times.segment}, {"unfold", times.unfold},
          {"pack", times.pack},     {"export", times.exporting}, {"metrics", times.metrics},
          {"total", total_seconds}};
}

}  // namespace

json make_report(std::span<const PrimitiveReport> primitives, std::span<const AtlasReport> shared,
                 const JobOptions& options, const StageTimes& times, double total_seconds) {
  std::vector<AtlasMetrics> atlases;
  json per_primitive = json::array();
  std::uint64_t scaled_down = 0;
  for (const auto& p : primitives) {
    atlases.push_back(p.metrics);
    scaled_down += p.charts_scaled_down;
    json entry = to_json(p.metrics);
    entry["mesh"] = p.primitive->mesh;
    entry["primitive"] = p.primitive->primitive;
    entry["uv_set"] = p.written.uv_set;
    entry["vertices_in"] = p.written.vertices_in;
    entry["vertices_out"] = p.written.vertices_out;
    entry["compression"] = p.written.draco ? "draco" : "none";
    per_primitive.push_back(std::move(entry));
  }
  json shared_json = json::array();
  if (!shared.empty()) {
    atlases.clear();
    for (const auto& a : shared) {
      atlases.push_back(a.metrics);
      json entry = to_json(a.metrics);
      entry["primitives"] = a.primitives;
      shared_json.push_back(std::move(entry));
    }
  }
  AtlasMetrics total = combine_atlases(atlases);
  total.chart_metrics.clear();
  json summary = to_json(total);
  summary["charts_scaled_down"] = scaled_down;
  summary["timings"] = timings_json(times, total_seconds);
  json out = {{"version", 1},
              {"summary", std::move(summary)},
              {"primitives", std::move(per_primitive)},
              {"repairs", repairs_json(primitives)},
              {"quality_gate", gate_json(primitives)},
              {"options", to_json(options)}};
  if (!shared.empty()) out["atlases"] = std::move(shared_json);
  return out;
}

}  // namespace unfold
