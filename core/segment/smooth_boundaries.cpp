// smooth_boundaries: wears away the one-face teeth of chart boundaries, one disc-preserving move at a time.
#include "segment/smooth_boundaries.h"

#include <cmath>
#include <numbers>

#include "segment/disc_rule.h"

namespace unfold {
namespace {

constexpr int kPasses = 4;                   // passes over all faces: each wears away one layer of teeth
constexpr std::size_t kPollEvery = 1u << 14;  // faces between cancellation polls

class Smoother {
 public:
  Smoother(const Topology& t, const SegmentOptions& options, std::vector<FaceIndex>& chart_of,
           std::uint32_t count)
      : t_(t),
        cos_deviation_(std::cos(options.max_normal_deviation * std::numbers::pi / 180.0)),
        cos_hard_(std::cos(options.hard_angle * std::numbers::pi / 180.0)),
        chart_of_(chart_of),
        normal_sum_(count, Eigen::Vector3d::Zero()) {
    for (FaceIndex f = 0; f < t.faces.size(); ++f)
      if (chart_of[f] != kNone) normal_sum_[chart_of[f]] += t.areas[f] * t.normals[f];
  }

  Status run(RunContext& run) {
    for (int pass = 0; pass < kPasses; ++pass) {
      std::size_t moved = 0;
      for (FaceIndex f = 0; f < t_.faces.size(); ++f) {
        if (f % kPollEvery == 0) UNFOLD_RETURN_IF_ERROR(run.check());
        moved += try_move(f);
      }
      if (moved == 0) break;
    }
    return {};
  }

 private:
  // The chart holding two of f's linked neighbours when its own chart holds at most one, else kNone.
  FaceIndex pull(FaceIndex f) const {
    const FaceIndex own = chart_of_[f];
    FaceIndex c[3];
    int in_own = 0;
    for (int i = 0; i < 3; ++i) {
      const FaceIndex g = t_.neighbor[f][i];
      c[i] = g == kNone ? kNone : chart_of_[g];
      in_own += c[i] == own;
    }
    if (in_own > 1) return kNone;
    for (int i = 0; i < 3; ++i)
      if (c[i] != kNone && c[i] != own && (c[i] == c[(i + 1) % 3] || c[i] == c[(i + 2) % 3])) return c[i];
    return kNone;
  }

  // Moving f out of its chart keeps that chart a disc: f hangs on it by at most one edge, and f's third
  // vertex is in no other face of it (a disc's vertex has one fan, and f's edges at that vertex lead out).
  bool try_move(FaceIndex f) {
    const FaceIndex from = chart_of_[f];
    if (from == kNone) return false;
    const FaceIndex to = pull(f);
    if (to == kNone) return false;
    auto in_to = [&](FaceIndex g) { return chart_of_[g] == to; };
    if (t_.normals[f].dot(normal_sum_[to].normalized()) < cos_deviation_) return false;
    if (!disc_rule::soft_links(t_, f, cos_hard_, in_to)) return false;
    // Exactly two linked edges with `to` (three would close a hole): keeps_disc needs no vertex test then.
    if (!disc_rule::keeps_disc(std::span<const Triangle>(t_.faces),
                               std::span<const disc_rule::Links>(t_.neighbor), f, in_to,
                               [](VertexIndex) { return true; }))
      return false;
    normal_sum_[from] -= t_.areas[f] * t_.normals[f];
    normal_sum_[to] += t_.areas[f] * t_.normals[f];
    chart_of_[f] = to;
    return true;
  }

  const Topology& t_;
  double cos_deviation_, cos_hard_;
  std::vector<FaceIndex>& chart_of_;
  std::vector<Eigen::Vector3d> normal_sum_;  // area-weighted normal per chart
};

}  // namespace

Status smooth_boundaries(const Topology& topology, const SegmentOptions& options,
                         std::vector<FaceIndex>& chart_of, std::uint32_t chart_count, RunContext& run) {
  return Smoother(topology, options, chart_of, chart_count).run(run);
}

}  // namespace unfold
