#include "pipeline/halve_planar_charts.h"

#include <algorithm>

#include <Eigen/Geometry>

#include "param/planar_projection.h"
#include "segment/segment.h"

namespace unfold {
namespace {

double area_3d(const Chart& chart) {
  double area = 0.0;
  for (const Triangle& t : chart.triangles) {
    const Eigen::Vector3d& a = chart.positions[t[0]];
    area += 0.5 * (chart.positions[t[1]] - a).cross(chart.positions[t[2]] - a).norm();
  }
  return area;
}

//! The halves of one planar chart as flat charts, or nothing when it cannot be halved.
Result<std::optional<std::vector<FlatChart>>> halves_of(const Topology& topology, const FlatChart& flat,
                                                        const HalveOptions& options, RunContext& run) {
  std::vector<FaceIndex> faces = flat.chart.to_mesh_face;
  std::sort(faces.begin(), faces.end());
  const auto parts = halve_planar_chart(topology, faces, options.max_aspect);
  if (!parts) return std::optional<std::vector<FlatChart>>{};
  std::vector<FlatChart> out;
  for (const std::vector<FaceIndex>& part : *parts) {
    auto cut = disc_cut(topology, part, run);
    if (!cut) return std::unexpected(cut.error());
    Chart chart = cut->empty() ? make_chart(topology, part) : make_chart(topology, part, *cut);
    std::optional<ChartUv> uv = project_planar(chart);
    if (!uv)
      return std::optional<std::vector<FlatChart>>{};  // a part that leans out of tolerance: keep whole
    out.push_back(FlatChart{std::move(chart), std::move(*uv)});
  }
  return std::optional<std::vector<FlatChart>>{std::move(out)};
}

}  // namespace

Result<std::optional<HalvedCharts>> halve_dominant_planes(const Topology& topology,
                                                          const std::vector<FlatChart>& charts,
                                                          const HalveOptions& options, RunContext& run) {
  std::vector<double> areas;
  double total = 0.0;
  for (const FlatChart& flat : charts) total += areas.emplace_back(area_3d(flat.chart));
  std::optional<HalvedCharts> out;
  for (std::size_t c = 0; c < charts.size(); ++c) {
    const double share = total > 0.0 ? areas[c] / total : 0.0;
    std::optional<std::vector<FlatChart>> halves;
    if (share > options.min_share && share <= options.max_share && is_planar(charts[c].chart)) {
      auto halved = halves_of(topology, charts[c], options, run);
      if (!halved) return std::unexpected(halved.error());
      halves = std::move(*halved);
    }
    if (halves && !out)
      out.emplace().charts.assign(charts.begin(), charts.begin() + static_cast<std::ptrdiff_t>(c));
    if (!out) continue;
    if (!halves) {
      out->charts.push_back(charts[c]);
      continue;
    }
    ++out->halved;
    for (FlatChart& half : *halves) out->charts.push_back(std::move(half));
  }
  return out;
}

}  // namespace unfold
