// absorb_small_charts: dissolves tiny charts into their neighbours, one disc-preserving move at a time.
#include "segment/small_charts.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "segment/disc_rule.h"

namespace unfold {
namespace {

// Degrees beyond max_normal_deviation that a face of a tiny chart may deviate from the chart that absorbs it
// (90 with the defaults). Such faces are mostly the rim of a large chart that stopped growing exactly at the
// limit, or single tilted faces of a noisy scan: one sideways face costs a chart little, while a tiny chart
// costs a seam loop and packing space.
constexpr double kAbsorbSlack = 35.0;

class Absorber {
 public:
  Absorber(const Topology& t, const SegmentOptions& options, std::vector<FaceIndex>& chart_of,
           std::uint32_t& count)
      : t_(t),
        cos_absorb_deviation_(std::cos(std::min(180.0, options.max_normal_deviation + kAbsorbSlack) *
                                       std::numbers::pi / 180.0)),
        cos_hard_(std::cos(options.hard_angle * std::numbers::pi / 180.0)),
        chart_of_(chart_of),
        count_(count),
        normal_sum_(count, Eigen::Vector3d::Zero()),
        members_(count) {
    for (FaceIndex f = 0; f < t.faces.size(); ++f)
      if (chart_of[f] != kNone) {
        normal_sum_[chart_of[f]] += t.areas[f] * t.normals[f];
        members_[chart_of[f]].push_back(f);
      }
    build_vertex_faces();
  }

  Status run(std::size_t small, RunContext& run) {
    for (std::uint32_t chart = 0; chart < members_.size(); ++chart) {
      if (chart % 256 == 0) UNFOLD_RETURN_IF_ERROR(run.check());
      if (members_[chart].empty() || members_[chart].size() >= small) continue;
      dissolve(chart);
    }
    return {};
  }

 private:
  void build_vertex_faces() {
    start_.assign(t_.positions.size() + 1, 0);
    for (FaceIndex f = 0; f < t_.faces.size(); ++f)
      if (!t_.degenerate[f])
        for (VertexIndex v : t_.faces[f]) ++start_[v + 1];
    for (std::size_t v = 0; v < t_.positions.size(); ++v) start_[v + 1] += start_[v];
    vertex_faces_.resize(start_.back());
    std::vector<std::uint32_t> fill(start_.begin(), start_.end() - 1);
    for (FaceIndex f = 0; f < t_.faces.size(); ++f)
      if (!t_.degenerate[f])
        for (VertexIndex v : t_.faces[f]) vertex_faces_[fill[v]++] = f;
  }

  bool vertex_in(VertexIndex v, FaceIndex chart) const {
    for (std::uint32_t i = start_[v]; i < start_[v + 1]; ++i)
      if (chart_of_[vertex_faces_[i]] == chart) return true;
    return false;
  }

  bool keeps_disc(FaceIndex f, FaceIndex chart) const {
    return disc_rule::keeps_disc(
        std::span<const Triangle>(t_.faces), std::span<const disc_rule::Links>(t_.neighbor), f,
        [&](FaceIndex g) { return chart_of_[g] == chart; },
        [&](VertexIndex v) { return vertex_in(v, chart); });
  }

  bool soft_links(FaceIndex f, FaceIndex chart) const {
    return disc_rule::soft_links(t_, f, cos_hard_, [&](FaceIndex g) { return chart_of_[g] == chart; });
  }

  // The adjacent chart (other than `from`) that can take f with the least normal deviation, or kNone.
  FaceIndex target(FaceIndex f, FaceIndex from) const {
    FaceIndex best = kNone;
    double best_dot = cos_absorb_deviation_;
    for (FaceIndex g : t_.neighbor[f]) {
      if (g == kNone) continue;
      const FaceIndex chart = chart_of_[g];
      if (chart == from || chart == kNone || t_.normals[f].dot(t_.normals[g]) < cos_hard_) continue;
      const double dot = t_.normals[f].dot(normal_sum_[chart].normalized());
      if ((dot > best_dot || (dot == best_dot && chart < best)) && soft_links(f, chart) &&
          keeps_disc(f, chart)) {
        best = chart;
        best_dot = dot;
      }
    }
    return best;
  }

  void move(FaceIndex f, FaceIndex to) {
    normal_sum_[chart_of_[f]] -= t_.areas[f] * t_.normals[f];
    normal_sum_[to] += t_.areas[f] * t_.normals[f];
    chart_of_[f] = to;
    members_[to].push_back(f);
  }

  void dissolve(FaceIndex chart) {
    std::vector<FaceIndex> left = std::move(members_[chart]);
    members_[chart].clear();
    std::sort(left.begin(), left.end());
    for (bool moved = true; moved && !left.empty();) {
      moved = false;
      std::vector<FaceIndex> stay;
      for (FaceIndex f : left) {
        const FaceIndex to = target(f, chart);
        if (to != kNone) {
          move(f, to);
          moved = true;
        } else {
          stay.push_back(f);
        }
      }
      left = std::move(stay);
    }
    regroup(chart, left);
  }

  // The faces that stayed may no longer form a disc: regrow discs among them, the first keeping the old id.
  void regroup(FaceIndex chart, const std::vector<FaceIndex>& left) {
    for (FaceIndex f : left) chart_of_[f] = kNone;
    normal_sum_[chart].setZero();
    FaceIndex id = chart;
    for (FaceIndex seed : left) {
      if (chart_of_[seed] != kNone) continue;
      if (id == kNone) {
        id = count_++;
        normal_sum_.emplace_back(Eigen::Vector3d::Zero());
        members_.emplace_back();
      }
      grow(seed, id, left);
      id = kNone;
    }
  }

  void grow(FaceIndex seed, FaceIndex id, const std::vector<FaceIndex>& pool) {
    auto pending = [&](FaceIndex g) {
      return chart_of_[g] == kNone && !t_.degenerate[g] && std::binary_search(pool.begin(), pool.end(), g);
    };
    std::vector<FaceIndex> stack = {seed};
    chart_of_[seed] = id;
    add_member(seed, id);
    while (!stack.empty()) {
      const FaceIndex f = stack.back();
      stack.pop_back();
      for (FaceIndex g : t_.neighbor[f])
        if (g != kNone && pending(g) && soft_links(g, id) && keeps_disc(g, id)) {
          chart_of_[g] = id;
          add_member(g, id);
          stack.push_back(g);
        }
    }
  }

  void add_member(FaceIndex f, FaceIndex id) {
    normal_sum_[id] += t_.areas[f] * t_.normals[f];
    members_[id].push_back(f);
  }

  const Topology& t_;
  double cos_absorb_deviation_, cos_hard_;
  std::vector<FaceIndex>& chart_of_;
  std::uint32_t& count_;
  std::vector<Eigen::Vector3d> normal_sum_;
  std::vector<std::vector<FaceIndex>> members_;  // faces per chart (emptied while the chart dissolves)
  std::vector<std::uint32_t> start_;             // vertex -> faces, CSR
  std::vector<FaceIndex> vertex_faces_;
};

}  // namespace

Status absorb_small_charts(const Topology& topology, const SegmentOptions& options,
                           std::vector<FaceIndex>& chart_of, std::uint32_t& chart_count, RunContext& run) {
  if (options.small_chart_faces <= 1) return {};
  std::vector<std::uint32_t> sizes(chart_count, 0);
  for (FaceIndex chart : chart_of)
    if (chart != kNone) ++sizes[chart];
  if (std::none_of(sizes.begin(), sizes.end(),
                   [&](std::uint32_t n) { return n < std::uint32_t(options.small_chart_faces); }))
    return {};
  return Absorber(topology, options, chart_of, chart_count).run(std::size_t(options.small_chart_faces), run);
}

}  // namespace unfold
