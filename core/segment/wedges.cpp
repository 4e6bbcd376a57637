#include "segment/wedges.h"

#include <numeric>

namespace unfold {
namespace {

std::uint32_t find_root(std::vector<std::uint32_t>& parent, std::uint32_t x) {
  while (parent[x] != x) x = parent[x] = parent[parent[x]];
  return x;
}

void unite(std::vector<std::uint32_t>& parent, std::uint32_t a, std::uint32_t b) {
  a = find_root(parent, a);
  b = find_root(parent, b);
  if (a != b) parent[std::max(a, b)] = std::min(a, b);
}

}  // namespace

int twin_edge(const Patch& patch, FaceIndex g, VertexIndex a, VertexIndex b) {
  for (int j = 0; j < 3; ++j)
    if (patch.triangles[g][j] == b && patch.triangles[g][(j + 1) % 3] == a) return j;
  return -1;
}

std::vector<std::uint32_t> wedge_of_corner(const Patch& patch, const std::function<bool(FaceIndex, int)>& cut,
                                           std::uint32_t& count) {
  const std::size_t corners = 3 * patch.triangles.size();
  std::vector<std::uint32_t> parent(corners);
  std::iota(parent.begin(), parent.end(), 0u);
  for (FaceIndex f = 0; f < patch.triangles.size(); ++f)
    for (int i = 0; i < 3; ++i) {
      const FaceIndex g = patch.neighbor[f][i];
      if (g == kNone || g < f || cut(f, i)) continue;
      const VertexIndex a = patch.triangles[f][i], b = patch.triangles[f][(i + 1) % 3];
      const int j = twin_edge(patch, g, a, b);
      if (j < 0) continue;
      unite(parent, 3 * f + i, 3 * g + (j + 1) % 3);
      unite(parent, 3 * f + (i + 1) % 3, 3 * g + j);
    }
  std::vector<std::uint32_t> wedge(corners);
  std::vector<std::uint32_t> id_of_root(corners, kNone);
  count = 0;
  for (std::uint32_t c = 0; c < corners; ++c) {
    const std::uint32_t root = find_root(parent, c);
    if (id_of_root[root] == kNone) id_of_root[root] = count++;
    wedge[c] = id_of_root[root];
  }
  return wedge;
}

}  // namespace unfold
