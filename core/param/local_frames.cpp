#include "param/local_frames.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <string>

#include "param/chart_util.h"

namespace unfold {
namespace {

//! Same threshold as LSCM: below this shape factor (twice the area over the summed squared edges) a triangle
//! is a needle.
constexpr double kMinShape = 1e-8;

Eigen::Vector2d rot90(const Eigen::Vector2d& a) { return {-a.y(), a.x()}; }

TriangleFrame frame_of(const Eigen::Vector3d* p[3]) {
  TriangleFrame f;
  int base = 0;
  double longest = -1.0, size = 0.0;
  for (int k = 0; k < 3; ++k) {
    const double len2 = (*p[(k + 1) % 3] - *p[k]).squaredNorm();
    size += len2;
    if (len2 > longest) longest = len2, base = k;
  }
  if (!(size > 0.0)) return f;
  const double len = std::sqrt(longest);
  const Eigen::Vector3d e = (*p[(base + 1) % 3] - *p[base]) / len;
  const Eigen::Vector3d g = *p[(base + 2) % 3] - *p[base];
  const double height = std::max(g.cross(e).norm(), kMinShape * size / len);
  Eigen::Vector2d x[3];
  x[base] = Eigen::Vector2d::Zero();
  x[(base + 1) % 3] = Eigen::Vector2d(len, 0.0);
  x[(base + 2) % 3] = Eigen::Vector2d(g.dot(e), height);
  const double twice_area = len * height;
  for (int k = 0; k < 3; ++k) f.grad.col(k) = rot90(x[(k + 2) % 3] - x[(k + 1) % 3]) / twice_area;
  f.area = 0.5 * twice_area;
  return f;
}

}  // namespace

std::vector<TriangleFrame> triangle_frames(const Chart& chart) {
  std::vector<TriangleFrame> frames;
  frames.reserve(chart.triangles.size());
  for (const Triangle& t : chart.triangles) {
    const Eigen::Vector3d* p[3] = {&chart.positions[t[0]], &chart.positions[t[1]], &chart.positions[t[2]]};
    frames.push_back(frame_of(p));
  }
  return frames;
}

Status check_chart_and_uv(const Chart& chart, const std::vector<Eigen::Vector2d>& uv,
                          std::string_view method) {
  UNFOLD_RETURN_IF_ERROR(param_detail::check_chart_input(chart, method));
  const std::string m(method);
  if (uv.size() != chart.positions.size())
    return fail(Errc::invalid_argument, m + ": the start has the wrong number of UVs");
  for (const Eigen::Vector2d& q : uv)
    if (!q.allFinite()) return fail(Errc::unprocessable, m + ": the start has a non-finite UV");
  return {};
}

FreeVertices number_free_vertices(const Chart& chart) {
  const std::vector<char> used = param_detail::used_vertices(chart);
  FreeVertices free;
  free.index.assign(used.size(), -1);
  bool pinned = false;
  for (VertexIndex v = 0; v < used.size(); ++v) {
    if (!used[v]) continue;
    if (!pinned)
      free.pin = v, pinned = true;
    else
      free.index[v] = free.count++;
  }
  return free;
}

}  // namespace unfold
