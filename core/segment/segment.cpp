// segment: region growing by normal deviation, each chart kept a disc by construction (see disc_rule.h).
#include "segment/segment.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <queue>
#include <string>

#include "segment/components.h"
#include "segment/coplanar_charts.h"
#include "segment/cut_graph.h"
#include "segment/disc_rule.h"
#include "segment/flat_charts.h"
#include "segment/small_charts.h"
#include "segment/smooth_boundaries.h"

namespace unfold {
namespace {

//! Queue pops between cancellation polls: a few ms of work even on 2M-triangle meshes (a pop costs ~1 us),
//! so a cancelled job stops well within 20 ms of its DELETE.
constexpr std::size_t kPollEvery = 1u << 12;

struct Candidate {
  double cost;
  FaceIndex face;
  std::uint32_t chart_size;  // size of the chart when the cost was computed
  bool operator>(const Candidate& o) const { return cost != o.cost ? cost > o.cost : face > o.face; }
};
using CandidateQueue = std::priority_queue<Candidate, std::vector<Candidate>, std::greater<>>;

Status check_options(const SegmentOptions& options) {
  auto in_range = [](double degrees) { return std::isfinite(degrees) && degrees > 0.0 && degrees <= 180.0; };
  if (!in_range(options.max_normal_deviation))
    return fail(Errc::invalid_argument, "max_normal_deviation must be in (0, 180] degrees",
                "/max_normal_deviation");
  if (!in_range(options.hard_angle))
    return fail(Errc::invalid_argument, "hard_angle must be in (0, 180] degrees", "/hard_angle");
  if (!std::isfinite(options.compactness) || options.compactness < 0.0)
    return fail(Errc::invalid_argument, "compactness must be >= 0", "/compactness");
  if (options.small_chart_faces < 0)
    return fail(Errc::invalid_argument, "small_chart_faces must be >= 0", "/small_chart_faces");
  if (options.cones < 2 || options.cones > 64)
    return fail(Errc::invalid_argument, "cones must be in [2, 64]", "/cones");
  return {};
}

Status check_topology(const Topology& t) {
  const std::size_t m = t.faces.size();
  if (t.neighbor.size() != m || t.normals.size() != m || t.areas.size() != m || t.degenerate.size() != m)
    return fail(Errc::invalid_argument, "topology arrays differ in size");
  for (const Triangle& face : t.faces)
    for (VertexIndex v : face)
      if (v >= t.positions.size())
        return fail(Errc::invalid_argument, "topology face indexes a missing vertex");
  for (const auto& links : t.neighbor)
    for (FaceIndex g : links)
      if (g != kNone && g >= m) return fail(Errc::invalid_argument, "topology links a missing face");
  return {};
}

// Grows all charts, one after another, from the lowest-index unassigned face.
class Grower {
 public:
  Grower(const Topology& t, const SegmentOptions& options)
      : t_(t),
        cos_max_deviation_(std::cos(options.max_normal_deviation * std::numbers::pi / 180.0)),
        cos_hard_(std::cos(options.hard_angle * std::numbers::pi / 180.0)),
        chart_of_(t.faces.size(), kNone),
        vertex_chart_(t.positions.size(), kNone) {
    double total_area = 0.0;
    for (double a : t.areas) total_area += a;
    distance_weight_ = total_area > 0.0 ? options.compactness / std::sqrt(total_area) : 0.0;
  }

  //! Grows every chart; afterwards chart_of() holds each face's chart (kNone for degenerate faces).
  Status run(RunContext& run) {
    for (std::uint8_t d : t_.degenerate) live_ += d == 0;
    std::vector<FaceIndex> chart;
    for (FaceIndex seed = 0; seed < t_.faces.size(); ++seed) {
      if (t_.degenerate[seed] || chart_of_[seed] != kNone) continue;
      chart.clear();
      UNFOLD_RETURN_IF_ERROR(grow(seed, count_++, chart, run));
      assigned_ += chart.size();
      UNFOLD_RETURN_IF_ERROR(poll(0, run));  // many tiny charts also add up
    }
    return {};
  }

  std::vector<FaceIndex>& chart_of() { return chart_of_; }
  std::uint32_t& count() { return count_; }

 private:
  Eigen::Vector3d centroid(FaceIndex f) const {
    const Triangle& v = t_.faces[f];
    return (t_.positions[v[0]] + t_.positions[v[1]] + t_.positions[v[2]]) / 3.0;
  }

  // Angle to the chart's mean normal plus a small distance-to-seed term that keeps charts compact.
  double cost(FaceIndex f, const Eigen::Vector3d& mean) const {
    const double angle = std::acos(std::clamp(t_.normals[f].dot(mean), -1.0, 1.0));
    return angle + distance_weight_ * (centroid(f) - seed_centroid_).norm();
  }

  void add(FaceIndex f, FaceIndex chart, std::vector<FaceIndex>& faces) {
    chart_of_[f] = chart;
    for (VertexIndex v : t_.faces[f]) vertex_chart_[v] = chart;
    normal_sum_ += t_.areas[f] * t_.normals[f];
    faces.push_back(f);
  }

  void push_neighbors(FaceIndex f, CandidateQueue& queue, std::uint32_t size) {
    const Eigen::Vector3d mean = normal_sum_.normalized();
    for (FaceIndex g : t_.neighbor[f])
      if (g != kNone && chart_of_[g] == kNone && t_.normals[f].dot(t_.normals[g]) >= cos_hard_)
        queue.push({cost(g, mean), g, size});
  }

  Status grow(FaceIndex seed, FaceIndex chart, std::vector<FaceIndex>& faces, RunContext& run) {
    normal_sum_.setZero();
    seed_centroid_ = centroid(seed);
    add(seed, chart, faces);
    CandidateQueue queue;
    push_neighbors(seed, queue, 1);
    auto in_chart = [&](FaceIndex g) { return chart_of_[g] == chart; };
    auto vertex_in = [&](VertexIndex v) { return vertex_chart_[v] == chart; };
    while (!queue.empty()) {
      UNFOLD_RETURN_IF_ERROR(poll(faces.size(), run));
      const Candidate c = queue.top();
      queue.pop();
      if (chart_of_[c.face] != kNone) continue;
      const std::uint32_t size = std::uint32_t(faces.size());
      const Eigen::Vector3d mean = normal_sum_.normalized();
      if (c.chart_size < size) {  // the mean moved since this cost was computed: requeue if it got worse
        const double now = cost(c.face, mean);
        if (now > c.cost + 1e-12) {
          queue.push({now, c.face, size});
          continue;
        }
      }
      if (t_.normals[c.face].dot(mean) < cos_max_deviation_) continue;
      if (!disc_rule::soft_links(t_, c.face, cos_hard_, in_chart)) continue;  // hard edges stay seams
      if (!disc_rule::keeps_disc(std::span<const Triangle>(t_.faces),
                                 std::span<const disc_rule::Links>(t_.neighbor), c.face, in_chart, vertex_in))
        continue;
      add(c.face, chart, faces);
      push_neighbors(c.face, queue, size + 1);
    }
    return {};
  }

  // Counts one unit of work (`growing` faces are in the chart being grown) and every kPollEvery units polls
  // run.check(), then reports progress: a cancel from the progress callback stops the next poll.
  Status poll(std::size_t growing, RunContext& run) {
    if (++steps_ < next_poll_) return {};
    next_poll_ = steps_ + kPollEvery;
    UNFOLD_RETURN_IF_ERROR(run.check());
    run.progress("segment", live_ ? 0.9 * double(assigned_ + growing) / double(live_) : 0.9);
    return {};
  }

  const Topology& t_;
  double cos_max_deviation_, cos_hard_, distance_weight_ = 0.0;
  std::vector<FaceIndex> chart_of_;
  std::uint32_t count_ = 0;
  std::size_t steps_ = 0, next_poll_ = kPollEvery;  // units of work done, and when to poll next
  std::size_t assigned_ = 0, live_ = 0;              // faces in finished charts, and non-degenerate faces
  std::vector<FaceIndex> vertex_chart_;  // the last chart that touched each welded vertex (a per-chart stamp)
  Eigen::Vector3d normal_sum_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d seed_centroid_ = Eigen::Vector3d::Zero();
};

// Charts numbered by first appearance over ascending faces: ordered by smallest face, each list sorted.
Atlas to_atlas(const std::vector<FaceIndex>& chart_of, std::uint32_t count) {
  std::vector<FaceIndex> renumber(count, kNone);
  Atlas atlas;
  for (FaceIndex f = 0; f < chart_of.size(); ++f) {
    const FaceIndex chart = chart_of[f];
    if (chart == kNone) continue;
    if (renumber[chart] == kNone) {
      renumber[chart] = FaceIndex(atlas.charts.size());
      atlas.charts.emplace_back();
    }
    atlas.charts[renumber[chart]].push_back(f);
  }
  return atlas;
}

// The cuts of the planar charts that are not discs (see Atlas::cuts); `planar` is indexed
// by the ids of chart_of, the atlas's charts by first appearance.
Status cut_planar_charts(const Topology& topology, const std::vector<FaceIndex>& chart_of,
                         const std::vector<std::uint8_t>& planar, const SegmentOptions& options, Atlas& atlas,
                         RunContext& run) {
  if (planar.empty()) return {};
  for (std::size_t c = 0; c < atlas.charts.size(); ++c) {
    const std::vector<FaceIndex>& faces = atlas.charts[c];
    if (!planar[chart_of[faces.front()]] || is_disc(topology, faces)) continue;
    auto cut = cut_to_disc(topology, faces, options.cones, run);
    if (!cut) return std::unexpected(cut.error());
    if (atlas.cuts.empty()) atlas.cuts.resize(atlas.charts.size());
    atlas.cuts[c] = std::move(cut->half_edges);
  }
  return {};
}

// Charts with at least one face.
std::uint32_t live_charts(const std::vector<FaceIndex>& chart_of, std::uint32_t count) {
  std::vector<std::uint8_t> used(count, 0);
  for (FaceIndex c : chart_of)
    if (c != kNone && c < count) used[c] = 1;
  return std::uint32_t(std::count(used.begin(), used.end(), 1));
}

// max_charts: absorption again and again with doubling thresholds until few enough charts remain or the
// threshold passes the mesh size.
Status merge_down_to_max_charts(const Topology& topology, const SegmentOptions& options,
                                std::vector<FaceIndex>& chart_of, std::uint32_t& count, RunContext& run) {
  if (options.max_charts == 0) return {};
  SegmentOptions merging = options;
  merging.max_normal_deviation = 180.0;
  const auto faces = static_cast<long long>(topology.faces.size());
  for (long long threshold = 2LL * std::max(options.small_chart_faces, 1);
       live_charts(chart_of, count) > options.max_charts && threshold <= 2 * faces; threshold *= 2) {
    merging.small_chart_faces = int(std::min<long long>(threshold, 1LL << 30));
    UNFOLD_RETURN_IF_ERROR(absorb_small_charts(topology, merging, chart_of, count, run));
  }
  return {};
}

}  // namespace

Result<std::vector<std::uint32_t>> disc_cut(const Topology& topology, std::span<const FaceIndex> faces,
                                            RunContext& run) {
  if (is_disc(topology, faces)) return std::vector<std::uint32_t>{};
  auto cut = cut_to_disc(topology, faces, SegmentOptions{}.cones, run);
  if (!cut) return std::unexpected(cut.error());
  return std::move(cut->half_edges);
}

Result<Atlas> segment(const Topology& topology, const SegmentOptions& options, RunContext& run) {
  UNFOLD_RETURN_IF_ERROR(check_options(options));
  UNFOLD_RETURN_IF_ERROR(check_topology(topology));
  if (options.mode == SegmentationMode::none) return segment_components(topology, options, run);
  Grower grower(topology, options);
  UNFOLD_RETURN_IF_ERROR(grower.run(run));
  UNFOLD_RETURN_IF_ERROR(absorb_small_charts(topology, options, grower.chart_of(), grower.count(), run));
  UNFOLD_RETURN_IF_ERROR(merge_down_to_max_charts(topology, options, grower.chart_of(), grower.count(), run));
  UNFOLD_RETURN_IF_ERROR(smooth_boundaries(topology, options, grower.chart_of(), grower.count(), run));
  std::vector<std::uint8_t> planar;
  if (options.coplanar_degrees > 0.0)
    planar = join_coplanar_charts(topology, grower.chart_of(), grower.count(), options.coplanar_degrees);
  // After the coplanar joins: a face with holes is one chart then, and no flat join takes a piece of it.
  std::size_t flat_joins = 0;
  if (options.flat_curvature > 0.0)
    flat_joins = join_flat_charts(topology, grower.chart_of(), grower.count(), options.flat_curvature,
                                  options.hard_angle);
  UNFOLD_RETURN_IF_ERROR(run.check());  // a cancel during the last stretch of work still wins
  Atlas atlas = to_atlas(grower.chart_of(), grower.count());
  atlas.flat_joins = flat_joins;
  UNFOLD_RETURN_IF_ERROR(cut_planar_charts(topology, grower.chart_of(), planar, options, atlas, run));
  run.progress("segment", 1.0);
  return atlas;
}

}  // namespace unfold
