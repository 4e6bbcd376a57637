#include "pipeline/atlas_builder.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <variant>
#include <vector>

#include "metrics/metrics.h"
#include "param/param.h"
#include "segment/segment.h"

namespace unfold {
namespace {

//! Charts whose mean angle distortion exceeds this are split: on coarse curved meshes the curvature sits
//! in few vertices and even a conformal map cannot keep the triangles' angles.
constexpr double kMaxChartQc = 1.2;

class StageTimer {
 public:
  explicit StageTimer(double& total) : total_(total), start_(std::chrono::steady_clock::now()) {}
  ~StageTimer() {
    total_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

 private:
  double& total_;
  std::chrono::steady_clock::time_point start_;
};

// Says why a flattened chart must be split, or nothing when it passes the gate. Methods with a fixed convex
// boundary trade distortion for their flip-free guarantee: only flips and overlaps count against them.
// With segmentation `none` the user asked for whole components: distortion never splits them either.
// Charts whose L2 stretch exceeds max_stretch are split: LSCM stays conformal but grows area distortion on
// strongly curved charts, and smaller charts bring it back down.
std::uint64_t* gate_failure(const Chart& chart, const Result<ChartUv>& uv, const MethodOptions& method,
                            double max_stretch, bool judge_distortion, GateReport& report) {
  if (!uv) return &report.split_failed;
  const ChartGate gate = check_chart(chart.positions, chart.triangles, uv->uv);
  if (gate.flipped > 0 || gate.degenerate > 0) return &report.split_flipped;
  if (gate.self_overlap) return &report.split_overlap;
  const bool distorted = gate.stretch_l2 > max_stretch || gate.qc_mean > kMaxChartQc;
  if (distorted && judge_distortion && !fixes_boundary(method)) return &report.split_stretch;
  return nullptr;
}

//! Charts with at least this many faces whose boundary is longer than kRaggedBoundary * sqrt(faces) edges
//! are split before they are unfolded: on dense noisy scans nearly all of them (102 of 107 on a 2M-triangle
//! noisy sphere) overlap themselves under a free-boundary method and would be split after a wasted solve. A
//! round chart's boundary is about 2.5 sqrt(faces) edges, a square grid's about 2.9 sqrt(faces).
constexpr std::size_t kPresplitFaces = 8192;
constexpr double kRaggedBoundary = 10.0;

// True when a big chart's boundary is ragged enough to be split before unfolding. `faces` is sorted.
bool presplit(const Topology& topology, const std::vector<FaceIndex>& faces, const MethodOptions& method) {
  if (faces.size() < kPresplitFaces || fixes_boundary(method)) return false;
  std::size_t boundary = 0;
  for (FaceIndex f : faces)
    for (FaceIndex g : topology.neighbor[f])
      boundary += g == kNone || !std::binary_search(faces.begin(), faces.end(), g);
  return double(boundary) > kRaggedBoundary * std::sqrt(double(faces.size()));
}

// The fallback chain's flip-free step: when LSCM flipped a chart, SLIM (locally injective by construction) may
// unfold it whole instead of splitting it. Returns the SLIM unfolding when it passes the gate.
std::optional<ChartUv> slim_fallback(const Chart& chart, const MethodOptions& method, RunContext& run,
                                     GateReport& report) {
  if (!std::holds_alternative<LscmOptions>(method)) return std::nullopt;
  const MethodOptions slim_method = SlimOptions{};
  Result<ChartUv> uv = parameterize(chart, slim_method, run);
  GateReport ignored;
  if (!uv || gate_failure(chart, uv, slim_method, 0.0, false, ignored)) return std::nullopt;
  ++report.fallback_slim;
  return std::move(*uv);
}

// Flattens every chart; a chart that fails the gate is split and its parts retried. Work is a stack so the
// output order is a deterministic depth-first order of the segmentation's charts.
// A chart waiting to be flattened; `cut` is set for the whole components of segmentation `none`.
struct PendingChart {
  std::vector<FaceIndex> faces;
  std::optional<std::vector<std::uint32_t>> cut;
};

std::vector<PendingChart> pending_charts(Atlas atlas) {
  std::vector<PendingChart> work;
  for (std::size_t c = atlas.charts.size(); c-- > 0;) {
    work.push_back({std::move(atlas.charts[c]), std::nullopt});
    if (!atlas.cuts.empty()) work.back().cut = std::move(atlas.cuts[c]);
  }
  return work;
}

Result<std::vector<FlatChart>> flatten_charts(const Topology& topology, Atlas atlas, const JobOptions& options,
                                              RunContext& run, GateReport& report) {
  const MethodOptions& method = options.method;
  const std::uint32_t max_charts = options.segment.max_charts;
  std::vector<PendingChart> work = pending_charts(std::move(atlas));
  const double total = static_cast<double>(topology.faces.size());
  double done = 0;
  std::vector<FlatChart> flat;
  while (!work.empty()) {
    UNFOLD_RETURN_IF_ERROR(run.check());
    std::vector<FaceIndex> faces = std::move(work.back().faces);
    const std::optional<std::vector<std::uint32_t>> cut = std::move(work.back().cut);
    work.pop_back();
    if (!cut && std::is_sorted(faces.begin(), faces.end()) && presplit(topology, faces, method)) {
      ++report.presplit_ragged;
      auto parts = split_chart(topology, faces, run);
      if (!parts) return std::unexpected(parts.error());
      for (auto it = parts->rbegin(); it != parts->rend(); ++it) work.push_back({std::move(*it), std::nullopt});
      continue;
    }
    Chart chart = cut ? make_chart(topology, faces, *cut) : make_chart(topology, faces);
    Result<ChartUv> uv = parameterize(chart, method, run);
    if (!uv && (uv.error().code == Errc::cancelled || uv.error().code == Errc::timeout))
      return std::unexpected(uv.error());
    // Distortion splits stop once the atlas would exceed max_charts (flips and overlaps still split).
    const bool below_max = max_charts == 0 || flat.size() + work.size() + 2 <= max_charts;
    std::uint64_t* failure = gate_failure(chart, uv, method, options.gate.max_stretch, !cut && below_max, report);
    if (failure == &report.split_flipped) {
      UNFOLD_RETURN_IF_ERROR(run.check());
      if (auto rescued = slim_fallback(chart, method, run, report)) {
        uv = std::move(*rescued);
        failure = nullptr;
      }
    }
    if (failure && faces.size() > 1) {
      ++*failure;
      auto parts = split_chart(topology, faces, run);
      if (!parts) return std::unexpected(parts.error());
      for (auto it = parts->rbegin(); it != parts->rend(); ++it) work.push_back({std::move(*it), std::nullopt});
      continue;
    }
    if (!uv) return fail(Errc::internal, "could not flatten a single triangle: " + uv.error().message);
    done += static_cast<double>(faces.size());
    run.progress("unfold", done / total);
    report.solver_iterations += std::uint64_t(std::max(uv->iterations, 0));
    report.solver_iterations_max = std::max<std::uint64_t>(report.solver_iterations_max, std::max(uv->iterations, 0));
    if (std::isfinite(uv->residual)) report.solver_residual_max = std::max(report.solver_residual_max, uv->residual);
    flat.push_back({std::move(chart), std::move(*uv)});
  }
  return flat;
}

}  // namespace

Result<UnfoldedPrimitive> unfold_primitive(const TriangleMesh& mesh, const JobOptions& options, RunContext& run,
                                           StageTimes& times) {
  UnfoldedPrimitive result;
  result.mesh = &mesh;
  Atlas atlas;
  {
    StageTimer timer(times.segment);
    run.progress("segment", 0.0);
    auto built = build_topology(mesh, run);
    if (!built) return std::unexpected(built.error());
    result.topology = std::move(*built);
    auto segmented = segment(result.topology, options.segment, run);
    if (!segmented) return std::unexpected(segmented.error());
    atlas = std::move(*segmented);
  }
  result.repairs = result.topology.repairs;
  result.gate.charts_segmented = atlas.charts.size();
  result.gate.cones = atlas.cones;
  {
    StageTimer timer(times.unfold);
    auto flat = flatten_charts(result.topology, std::move(atlas), options, run, result.gate);
    if (!flat) return std::unexpected(flat.error());
    result.charts = std::move(*flat);
  }
  result.gate.charts_final = result.charts.size();
  return result;
}

Result<PrimitiveAtlas> build_atlas(const TriangleMesh& mesh, const JobOptions& options, RunContext& run,
                                   StageTimes& times) {
  auto unfolded = unfold_primitive(mesh, options, run, times);
  if (!unfolded) return std::unexpected(unfolded.error());
  auto packed = pack_primitives(std::span<const UnfoldedPrimitive>(&*unfolded, 1), options, run, times);
  if (!packed) return std::unexpected(packed.error());
  return std::move(packed->front());
}

}  // namespace unfold
