// segment_components: connected components through face links, each cut to a disc (cut_graph.h).
#include "segment/components.h"

#include <algorithm>

#include "segment/cut_graph.h"

namespace unfold {
namespace {

// Faces reachable from `seed` through links, sorted; marks them in `seen`.
std::vector<FaceIndex> component_of(const Topology& topology, FaceIndex seed, std::vector<std::uint8_t>& seen) {
  std::vector<FaceIndex> faces = {seed}, stack = {seed};
  seen[seed] = 1;
  while (!stack.empty()) {
    const FaceIndex f = stack.back();
    stack.pop_back();
    for (FaceIndex g : topology.neighbor[f])
      if (g != kNone && !seen[g] && !topology.degenerate[g]) {
        seen[g] = 1;
        faces.push_back(g);
        stack.push_back(g);
      }
  }
  std::sort(faces.begin(), faces.end());
  return faces;
}

}  // namespace

Result<Atlas> segment_components(const Topology& topology, const SegmentOptions& options, RunContext& run) {
  Atlas atlas;
  std::vector<std::uint8_t> seen(topology.faces.size(), 0);
  std::size_t done = 0;
  for (FaceIndex seed = 0; seed < topology.faces.size(); ++seed) {
    if (seen[seed] || topology.degenerate[seed]) continue;
    std::vector<FaceIndex> faces = component_of(topology, seed, seen);
    auto cut = cut_to_disc(topology, faces, options.cones, run);
    if (!cut) return std::unexpected(cut.error());
    atlas.cones += cut->cones;
    done += faces.size();
    atlas.charts.push_back(std::move(faces));
    atlas.cuts.push_back(std::move(cut->half_edges));
    if (atlas.charts.size() % 1024 == 0) {
      UNFOLD_RETURN_IF_ERROR(run.check());
      run.progress("segment", double(done) / double(topology.faces.size()));
    }
  }
  UNFOLD_RETURN_IF_ERROR(run.check());
  run.progress("segment", 1.0);
  return atlas;
}

}  // namespace unfold
