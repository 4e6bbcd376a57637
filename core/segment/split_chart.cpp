// split_chart: two regions grown at once from far-apart faces by BFS under the disc rule; faces neither can
// take seed further regions.
#include <algorithm>
#include <deque>
#include <utility>

#include "segment/disc_rule.h"
#include "segment/patch.h"
#include "segment/segment.h"

namespace unfold {
namespace {

// The face reached last by a BFS over the patch's links from `from` (its farthest face, ties by BFS order).
FaceIndex farthest(const Patch& patch, FaceIndex from) {
  std::vector<std::uint8_t> seen(patch.faces.size(), 0);
  std::deque<FaceIndex> queue = {from};
  seen[from] = 1;
  FaceIndex last = from;
  while (!queue.empty()) {
    last = queue.front();
    queue.pop_front();
    for (FaceIndex g : patch.neighbor[last])
      if (g != kNone && !seen[g]) {
        seen[g] = 1;
        queue.push_back(g);
      }
  }
  return last;
}

class RegionGrower {
 public:
  explicit RegionGrower(const Patch& patch) : patch_(patch), region_of_(patch.faces.size(), kNone) {
    vertex_region_[0].assign(patch.vertices.size(), kNone);
    vertex_region_[1].assign(patch.vertices.size(), kNone);
  }

  //! Starts a region at `face` using membership slot `slot` (0 or 1); returns the region id.
  std::uint32_t seed(FaceIndex face, int slot) {
    const std::uint32_t region = regions_++;
    slot_.push_back(slot);
    add(face, region);
    return region;
  }

  //! BFS until no queued face can join its region.
  Status grow(RunContext& run) {
    while (!queue_.empty()) {
      if (++steps_ % 4096 == 0) UNFOLD_RETURN_IF_ERROR(run.check());
      const auto [face, region] = queue_.front();
      queue_.pop_front();
      if (region_of_[face] != kNone) continue;
      const auto& members = vertex_region_[slot_[region]];
      auto in_region = [&](FaceIndex g) { return region_of_[g] == region; };
      auto vertex_in = [&](VertexIndex v) { return members[v] == region; };
      if (disc_rule::keeps_disc(std::span<const Triangle>(patch_.triangles),
                                std::span<const disc_rule::Links>(patch_.neighbor), face, in_region,
                                vertex_in))
        add(face, region);
    }
    return {};
  }

  std::uint32_t region_of(FaceIndex face) const { return region_of_[face]; }
  std::uint32_t regions() const { return regions_; }

 private:
  void add(FaceIndex face, std::uint32_t region) {
    region_of_[face] = region;
    for (VertexIndex v : patch_.triangles[face]) vertex_region_[slot_[region]][v] = region;
    for (FaceIndex g : patch_.neighbor[face])
      if (g != kNone && region_of_[g] == kNone) queue_.emplace_back(g, region);
  }

  const Patch& patch_;
  std::vector<std::uint32_t> region_of_;
  std::vector<std::uint32_t>
      vertex_region_[2];   // per slot: the last region of that slot touching each vertex
  std::vector<int> slot_;  // per region
  std::uint32_t regions_ = 0;
  std::size_t steps_ = 0;  // queue pops over all grow() calls, for polling run.check()
  std::deque<std::pair<FaceIndex, std::uint32_t>> queue_;
};

}  // namespace

Result<std::vector<std::vector<FaceIndex>>> split_chart(const Topology& topology,
                                                        std::span<const FaceIndex> faces, RunContext& run) {
  if (faces.size() < 2) return fail(Errc::invalid_argument, "split_chart needs at least two faces");
  auto patch = make_patch(topology, faces);
  if (!patch) return std::unexpected(patch.error());
  const FaceIndex a = farthest(*patch, 0);
  FaceIndex b = farthest(*patch, a);
  if (b == a) b = a == 0 ? 1 : 0;  // `a` has no linked face in the set: any other face will do
  RegionGrower grower(*patch);
  grower.seed(a, 0);
  grower.seed(b, 1);
  UNFOLD_RETURN_IF_ERROR(grower.grow(run));
  for (FaceIndex f = 0; f < patch->faces.size(); ++f) {
    if (grower.region_of(f) != kNone) continue;
    grower.seed(f, 0);  // later regions take slot 0 one at a time; their ids differ from every earlier stamp
    UNFOLD_RETURN_IF_ERROR(grower.grow(run));
  }
  std::vector<std::vector<FaceIndex>> parts(grower.regions());
  for (FaceIndex f = 0; f < patch->faces.size(); ++f) parts[grower.region_of(f)].push_back(patch->faces[f]);
  for (auto& part : parts) std::sort(part.begin(), part.end());
  std::sort(parts.begin(), parts.end(), [](const auto& x, const auto& y) { return x.front() < y.front(); });
  return parts;
}

}  // namespace unfold
