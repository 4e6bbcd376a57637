#include "pipeline/atlas_builder.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <mutex>
#include <optional>
#include <string>
#include <tuple>
#include <variant>
#include <vector>

#include "metrics/metrics.h"
#include "param/param.h"
#include "param/planar_projection.h"
#include "pipeline/halve_planar_charts.h"
#include "pipeline/merge_charts.h"
#include "pipeline/split_long_chart.h"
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

// True when a big chart's boundary is ragged enough to be split before unfolding. `faces` is sorted. A bit
// per mesh face marks the chart: a binary search per neighbour cost 2.7 s of 24 on the 2M-triangle sphere.
bool presplit(const Topology& topology, const std::vector<FaceIndex>& faces, const MethodOptions& method) {
  if (faces.size() < kPresplitFaces || fixes_boundary(method)) return false;
  std::vector<bool> inside(topology.faces.size(), false);
  for (FaceIndex f : faces) inside[f] = true;
  std::size_t boundary = 0;
  for (FaceIndex f : faces)
    for (FaceIndex g : topology.neighbor[f]) boundary += g == kNone || !inside[g];
  return double(boundary) > kRaggedBoundary * std::sqrt(double(faces.size()));
}

// Charts of at most this many vertices times polish iterations keep every iterate of their polish (16 bytes a
// vertex an iteration, 64 MiB at most) so that a shorter polish is picked without polishing again. Bigger
// ones (only segmentation `none` makes them) polish again for every try.
constexpr std::size_t kMaxTracedUvs = std::size_t(1) << 22;

// The hybrid through the gate. Its LSCM start is judged first, and a start that fails is returned unpolished,
// to be split: on the corpus the polish rescued 23 of 426 such charts, and polishing the others was a third of
// the unfold stage's work (two thirds on a 1.4M-triangle scan). A polish that fails where its start passed
// (mostly: its boundary came to overlap itself) gives way to the longest polish that passes, found by
// bisection on the iteration count between the start and the full polish. Returns the unfolding and why it
// fails the gate (nullptr when it passes).
std::pair<Result<ChartUv>, std::uint64_t*> gated_hybrid(const Chart& chart, const HybridOptions& polish,
                                                         double max_stretch, bool judge_distortion, RunContext& run,
                                                         GateReport& report) {
  const auto judged = [&](Result<ChartUv> uv) {
    std::uint64_t* failure = gate_failure(chart, uv, polish, max_stretch, judge_distortion, report);
    return std::pair{std::move(uv), failure};
  };
  Result<ChartUv> lscm_start = hybrid_start(chart, run);
  if (!lscm_start) return judged(std::move(lscm_start));
  const std::vector<Eigen::Vector2d> start = std::move(lscm_start->uv);
  const auto polished = [&](int iterations, std::vector<double>* energies = nullptr,
                            std::vector<std::vector<Eigen::Vector2d>>* iterates = nullptr) {
    HybridOptions options = polish;
    options.iterations = iterations;
    return hybrid_from(chart, start, options, run, energies, iterates);
  };
  auto best = judged(polished(0));
  if (best.second || polish.iterations == 0) return best;

  std::vector<double> energies;
  std::vector<std::vector<Eigen::Vector2d>> iterates;
  const bool traced = chart.positions.size() * std::size_t(polish.iterations) <= kMaxTracedUvs;
  auto full = judged(polished(polish.iterations, traced ? &energies : nullptr, traced ? &iterates : nullptr));
  if (!full.second) return full;
  if (!full.first) {  // a polish that could not run keeps its start, unless the job is being stopped
    const Errc code = full.first.error().code;
    return code == Errc::cancelled || code == Errc::timeout ? std::move(full) : std::move(best);
  }
  ++report.polish_shortened;
  for (int good = 0, bad = polish.iterations; bad - good > 1;) {
    const int mid = good + (bad - good) / 2;
    HybridOptions options = polish;
    options.iterations = mid;
    auto tried = judged(traced ? hybrid_prefix(chart, start, energies, iterates, options) : polished(mid));
    if (tried.second) {
      bad = mid;
    } else {
      good = mid;
      best = std::move(tried);
    }
  }
  return best;
}

//! Charts above this many faces that a conformal method flipped are split rather than given to SLIM: its
//! iterations cost seconds there (a 0.95M-triangle genus-3 surface spent 8 of 13 s on 12 such charts, half of
//! which SLIM could not rescue), and the split parts unfold in a fraction of that.
constexpr std::size_t kMaxSlimFaces = 8192;

// The fallback chain's flip-free step: when a conformal method (bff, lscm, the hybrid) flipped a chart of at
// most kMaxSlimFaces faces, SLIM (locally injective by construction) may unfold it whole instead of splitting
// it. Returns the SLIM unfolding when it passes the gate.
std::optional<ChartUv> slim_fallback(const Chart& chart, const MethodOptions& method, RunContext& run,
                                     GateReport& report) {
  if (!std::holds_alternative<BffOptions>(method) && !std::holds_alternative<LscmOptions>(method) &&
      !std::holds_alternative<HybridOptions>(method))
    return std::nullopt;
  if (chart.triangles.size() > kMaxSlimFaces) return std::nullopt;
  const MethodOptions slim_method = SlimOptions{};
  Result<ChartUv> uv = parameterize(chart, slim_method, run);
  GateReport ignored;
  if (!uv || gate_failure(chart, uv, slim_method, 0.0, false, ignored)) return std::nullopt;
  ++report.fallback_slim;
  return std::move(*uv);
}

// A chart waiting to be flattened; `cut` is set for the whole components of segmentation `none` and for
// joined coplanar charts with holes.
struct PendingChart {
  std::vector<FaceIndex> faces;
  std::optional<std::vector<std::uint32_t>> cut;
};

// One chart's turn in a wave: the unfolded chart when it passed the gate, else the parts to retry, and the
// gate's counts for this chart alone (summed after the wave, so that no task writes shared state).
struct ChartOutcome {
  std::optional<FlatChart> flat;
  std::vector<PendingChart> parts;
  GateReport counts;
  std::optional<Error> error;
};

void add_counts(GateReport& to, const GateReport& from) {
  to.split_flipped += from.split_flipped;
  to.split_overlap += from.split_overlap;
  to.split_stretch += from.split_stretch;
  to.split_failed += from.split_failed;
  to.presplit_ragged += from.presplit_ragged;
  to.fallback_slim += from.fallback_slim;
  to.fallback_lscm += from.fallback_lscm;
  to.planar += from.planar;
  to.polish_shortened += from.polish_shortened;
}

// Splits `faces` into the outcome's parts, in the order split_chart returns them.
void split_into(const Topology& topology, const std::vector<FaceIndex>& faces, RunContext& run,
                ChartOutcome& outcome) {
  auto parts = split_chart(topology, faces, run);
  if (!parts) {
    outcome.error = parts.error();
    return;
  }
  for (auto& part : *parts) outcome.parts.push_back({std::move(part), std::nullopt});
}

// Presplits, unfolds and gates one chart; reads only its inputs, so charts can be flattened concurrently.
// `judge_distortion`: whether distortion (above max_stretch) may split it; flips and overlaps always do.
ChartOutcome flatten_one(const Topology& topology, PendingChart pending, const MethodOptions& method,
                         double max_stretch, bool judge_distortion, RunContext& run) {
  ChartOutcome outcome;
  if (Status ok = run.check(); !ok) {
    outcome.error = ok.error();
    return outcome;
  }
  const std::vector<FaceIndex>& faces = pending.faces;
  const std::optional<std::vector<std::uint32_t>>& cut = pending.cut;
  if (!cut && std::is_sorted(faces.begin(), faces.end()) && presplit(topology, faces, method)) {
    ++outcome.counts.presplit_ragged;
    split_into(topology, faces, run, outcome);
    return outcome;
  }
  Chart chart = cut ? make_chart(topology, faces, *cut) : make_chart(topology, faces);
  const auto* polish = std::get_if<HybridOptions>(&method);
  const bool judge = !cut && judge_distortion;
  // A planar chart is laid flat exactly by projection, which is what a free-boundary method would converge
  // to.
  std::optional<ChartUv> projected = fixes_boundary(method) ? std::nullopt : project_planar(chart);
  if (projected) {
    ++outcome.counts.planar;
    polish = nullptr;
  }
  auto [uv, failure] =
      projected ? std::pair<Result<ChartUv>, std::uint64_t*>{std::move(*projected), nullptr}
      : polish  ? gated_hybrid(chart, *polish, max_stretch, judge, run, outcome.counts)
                : std::pair<Result<ChartUv>, std::uint64_t*>{parameterize(chart, method, run), nullptr};
  if (!uv && (uv.error().code == Errc::cancelled || uv.error().code == Errc::timeout)) {
    outcome.error = uv.error();
    return outcome;
  }
  if (!uv && !polish && !std::holds_alternative<LscmOptions>(method)) {
    // The chain's first step: a method that cannot unfold the chart at all (bff on a needle triangle whose
    // boundary tangents are parallel) gives way to LSCM, which lays out any chart, a single triangle too.
    if (Result<ChartUv> lscm_uv = parameterize(chart, LscmOptions{}, run)) {
      uv = std::move(lscm_uv);
      ++outcome.counts.fallback_lscm;
    }
  }
  if (!polish) failure = gate_failure(chart, uv, method, max_stretch, judge, outcome.counts);
  if (failure == &outcome.counts.split_flipped) {
    if (Status ok = run.check(); !ok) {
      outcome.error = ok.error();
      return outcome;
    }
    if (auto rescued = slim_fallback(chart, method, run, outcome.counts)) {
      uv = std::move(*rescued);
      failure = nullptr;
    }
  }
  if (failure && faces.size() > 1) {
    ++*failure;
    split_into(topology, faces, run, outcome);
    return outcome;
  }
  if (!uv) {
    outcome.error = Error{Errc::internal, "could not flatten a single triangle: " + uv.error().message};
    return outcome;
  }
  outcome.flat = FlatChart{std::move(chart), std::move(*uv)};
  return outcome;
}

// Reports the unfold stage's progress from concurrent tasks, never going backwards.
class UnfoldProgress {
 public:
  UnfoldProgress(const RunContext& run, double total) : run_(run), total_(total) {}
  void add(std::size_t faces) {
    std::lock_guard lock(mutex_);
    done_ += static_cast<double>(faces);
    run_.progress("unfold", done_ / total_);
  }

 private:
  const RunContext& run_;
  double total_;
  double done_ = 0;
  std::mutex mutex_;
};

// The charts of a split tree: a leaf holds its unfolding, an inner node the indices of its parts.
struct ChartNode {
  std::optional<FlatChart> flat;
  std::vector<std::size_t> parts;
};

// The leaves in depth-first order of the segmentation's charts and their parts: the order of the output.
std::vector<FlatChart> leaves_in_order(std::vector<ChartNode>& nodes, std::size_t roots) {
  std::vector<FlatChart> flat;
  std::vector<std::size_t> stack;
  for (std::size_t r = roots; r-- > 0;) stack.push_back(r);
  while (!stack.empty()) {
    ChartNode& node = nodes[stack.back()];
    stack.pop_back();
    if (node.flat) flat.push_back(std::move(*node.flat));
    for (auto it = node.parts.rbegin(); it != node.parts.rend(); ++it) stack.push_back(*it);
  }
  return flat;
}

// Flattens every chart; a chart that fails the gate is split and its parts retried. The charts are flattened
// in waves on the run's executor: every chart of a wave at once, each outcome kept at its chart's index, and
// the parts of the wave's splits, in chart order, form the next wave. Nothing depends on which thread ran
// what, so the output (the leaves in depth-first order) is the same for any number of threads.
// With max_charts, distortion splits are allowed in a wave only while the charts so far plus two per chart of
// the wave stay within the limit (decided per wave, so it does not depend on the threads either).
Result<std::vector<FlatChart>> flatten_charts(const Topology& topology, Atlas atlas, const JobOptions& options,
                                              RunContext& run, GateReport& report) {
  const MethodOptions& method = options.method;
  const std::size_t max_charts = options.segment.max_charts;
  std::size_t leaves = 0;
  std::vector<ChartNode> nodes(atlas.charts.size());
  std::vector<std::pair<std::size_t, PendingChart>> wave;  // node index, chart to flatten
  for (std::size_t c = 0; c < atlas.charts.size(); ++c) {
    wave.push_back({c, {std::move(atlas.charts[c]), std::nullopt}});
    // Segmentation `none` gives every chart a cut, empty for discs (it also marks the chart as a whole
    // component); `grow` only the joined coplanar charts that need one.
    const bool whole = options.segment.mode == SegmentationMode::none;
    if (!atlas.cuts.empty() && (whole || !atlas.cuts[c].empty()))
      wave.back().second.cut = std::move(atlas.cuts[c]);
  }
  UnfoldProgress progress(run, static_cast<double>(topology.faces.size()));
  RunContext quiet = run.without_progress();  // concurrent methods' sub-stage reports would interleave
  while (!wave.empty()) {
    UNFOLD_RETURN_IF_ERROR(run.check());
    // Biggest charts first, so that one long solve does not start last; the order only balances the load.
    std::vector<std::size_t> schedule(wave.size());
    for (std::size_t i = 0; i < wave.size(); ++i) schedule[i] = i;
    std::stable_sort(schedule.begin(), schedule.end(), [&](std::size_t a, std::size_t b) {
      return wave[a].second.faces.size() > wave[b].second.faces.size();
    });
    std::vector<ChartOutcome> outcomes(wave.size());
    const bool judge_distortion = max_charts == 0 || leaves + 2 * wave.size() <= max_charts;
    run.executor().parallel_for(wave.size(), [&](std::size_t k) {
      const std::size_t i = schedule[k];
      try {  // an executor's task must not throw: out of memory fails this job, not the helper thread
        outcomes[i] = flatten_one(topology, std::move(wave[i].second), method, options.gate.max_stretch,
                                  judge_distortion, quiet);
      } catch (const std::exception& e) {
        outcomes[i].error = Error{Errc::internal, std::string("unfolding a chart failed: ") + e.what()};
      }
      if (outcomes[i].flat) progress.add(outcomes[i].flat->chart.triangles.size());
    });
    std::vector<std::pair<std::size_t, PendingChart>> next;
    for (std::size_t i = 0; i < wave.size(); ++i) {
      ChartOutcome& outcome = outcomes[i];
      if (outcome.error) return std::unexpected(*outcome.error);
      add_counts(report, outcome.counts);
      const std::size_t n = wave[i].first;
      if (outcome.flat) {
        const ChartUv& uv = outcome.flat->uv;
        ++leaves;
        report.solver_iterations += std::uint64_t(std::max(uv.iterations, 0));
        report.solver_iterations_max = std::max<std::uint64_t>(report.solver_iterations_max, std::max(uv.iterations, 0));
        if (std::isfinite(uv.residual)) report.solver_residual_max = std::max(report.solver_residual_max, uv.residual);
      }
      nodes[n].flat = std::move(outcome.flat);
      for (PendingChart& part : outcome.parts) {
        const std::size_t child = nodes.size();
        nodes.emplace_back();
        nodes[n].parts.push_back(child);
        next.push_back({child, std::move(part)});
      }
    }
    wave = std::move(next);
  }
  return leaves_in_order(nodes, atlas.charts.size());
}

//! Only charts longer than this fraction of sqrt(UV area of all the primitive's charts) are cut for their
//! aspect: shorter strips pack between the others. On the corpus 0.5 lost no file's packing efficiency
//! (0.25 cost FlightHelmet 0.023 and CesiumMilkTruck_draco 0.012; 1.0 dropped CesiumMan's gain).
constexpr double kLongChartLength = 0.5;

// Cuts the long thin charts across their length (split_long_chart.h), keeping the charts' order with each
// chart's pieces in its place.
std::vector<FlatChart> cut_long_charts(std::vector<FlatChart> charts, double max_aspect, GateReport& report) {
  if (max_aspect <= 0.0) return charts;
  double area = 0.0;
  for (const FlatChart& flat : charts) area += uv_area(flat);
  const LongChartOptions cut{.max_aspect = max_aspect,
                             .min_length = kLongChartLength * std::sqrt(area),
                             .rectangle_min_length = std::sqrt(area)};
  std::vector<FlatChart> out;
  out.reserve(charts.size());
  for (FlatChart& flat : charts) {
    std::vector<FlatChart> pieces = split_long_chart(flat, cut);
    if (pieces.size() == 1) {
      out.push_back(std::move(flat));
      continue;
    }
    ++report.split_long;
    for (FlatChart& piece : pieces) out.push_back(std::move(piece));
  }
  return out;
}

}  // namespace

Result<UnfoldedPrimitive> unfold_primitive(const TriangleMesh& mesh, const JobOptions& options, RunContext& run,
                                           StageTimes& times, const VertexAttributes& attributes) {
  UnfoldedPrimitive result;
  result.mesh = &mesh;
  Atlas atlas;
  {
    StageTimer timer(times.segment);
    run.progress("segment", 0.0);
    auto built = build_topology(mesh, run);
    if (!built) return std::unexpected(built.error());
    result.topology = std::move(*built);
    auto forced = cut_input_seams(mesh, attributes, options.seams, result.topology);
    if (!forced) return std::unexpected(forced.error());
    result.gate.forced_seams = *forced;
    SegmentOptions segmentation = options.segment;
    // A fixed boundary would bend a joined developable strip onto a circle: its pieces keep their shapes.
    if (fixes_boundary(options.method)) segmentation.flat_curvature = 0.0;
    auto segmented = segment(result.topology, segmentation, run);
    if (!segmented) return std::unexpected(segmented.error());
    atlas = std::move(*segmented);
  }
  result.repairs = result.topology.repairs;
  result.gate.charts_segmented = atlas.charts.size();
  result.gate.cones = atlas.cones;
  result.gate.flat_joined = atlas.flat_joins;
  {
    StageTimer timer(times.unfold);
    auto flat = flatten_charts(result.topology, std::move(atlas), options, run, result.gate);
    if (!flat) return std::unexpected(flat.error());
    if (options.gate.merge_charts && options.segment.mode == SegmentationMode::grow) {
      const MergeOptions merge{.method = options.method, .max_stretch = options.gate.max_stretch,
                               .max_qc = kMaxChartQc, .hard_angle = options.segment.hard_angle};
      auto merged = merge_small_charts(result.topology, std::move(*flat), merge, run);
      if (!merged) return std::unexpected(merged.error());
      result.gate.merged = merged->merged;
      *flat = std::move(merged->charts);
    }
    result.charts = cut_long_charts(std::move(*flat), options.gate.max_chart_aspect, result.gate);
    if (options.pack.texels_per_unit <= 0.0) {  // at a fixed density halves would not change the scale
      auto halved = halve_dominant_planes(result.topology, result.charts, HalveOptions{}, run);
      if (!halved) return std::unexpected(halved.error());
      if (*halved) result.halved = std::move((*halved)->charts), result.halved_charts = (*halved)->halved;
    }
  }
  result.gate.charts_final = result.charts.size();
  return result;
}

Result<PrimitiveAtlas> build_atlas(const TriangleMesh& mesh, const JobOptions& options, RunContext& run,
                                   StageTimes& times, const VertexAttributes& attributes) {
  auto unfolded = unfold_primitive(mesh, options, run, times, attributes);
  if (!unfolded) return std::unexpected(unfolded.error());
  auto packed = pack_primitives(std::span<const UnfoldedPrimitive>(&*unfolded, 1), options, run, times);
  if (!packed) return std::unexpected(packed.error());
  return std::move(packed->front());
}

}  // namespace unfold
