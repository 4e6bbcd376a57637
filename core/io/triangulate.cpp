#include "io/triangulate.h"

#include <string>

namespace unfold {

namespace {

bool repeats(const Triangle& t) { return t[0] == t[1] || t[1] == t[2] || t[0] == t[2]; }

}  // namespace

Result<std::vector<Triangle>> triangulate(std::span<const std::uint32_t> corners, int mode,
                                          std::uint32_t vertex_count) {
  for (std::size_t i = 0; i < corners.size(); ++i)
    if (corners[i] >= vertex_count)
      return fail(Errc::malformed_input, "index " + std::to_string(corners[i]) + " at position " +
                                             std::to_string(i) + " is out of range (" +
                                             std::to_string(vertex_count) + " vertices)");
  std::vector<Triangle> out;
  const std::size_t n = corners.size();
  if (mode == 4) {
    out.reserve(n / 3);
    for (std::size_t i = 0; i + 3 <= n; i += 3) out.push_back({corners[i], corners[i + 1], corners[i + 2]});
    return out;
  }
  if (n < 3) return out;
  out.reserve(n - 2);
  for (std::size_t i = 0; i + 2 < n; ++i) {
    Triangle t;
    if (mode == 5)
      t = {corners[i], corners[i + 1 + i % 2], corners[i + 2 - i % 2]};
    else
      t = {corners[i + 1], corners[i + 2], corners[0]};
    if (!repeats(t)) out.push_back(t);
  }
  return out;
}

}  // namespace unfold
