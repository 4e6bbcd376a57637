#include "metrics/metrics_json.h"

#include <cmath>

namespace unfold {
namespace {

//! JSON has no infinity or NaN: such figures are written as null (the schema allows it for reals).
nlohmann::json real(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }

nlohmann::json chart_json(const ChartMetrics& c) {
  return {{"triangles", c.triangles},
          {"area_3d", real(c.area_3d)},
          {"area_uv", real(c.area_uv)},
          {"stretch_l2", real(c.stretch_l2)},
          {"stretch_linf", real(c.stretch_linf)},
          {"qc_mean", real(c.qc_mean)},
          {"flipped", c.flipped},
          {"texel_density", real(c.texel_density)},
          {"texels_per_unit", real(c.texel_density)},
          {"page", c.page}};
}

}  // namespace

nlohmann::json to_json(const AtlasMetrics& m) {
  nlohmann::json j = {
      {"triangles", m.triangles},
      {"charts", m.charts},
      {"flipped", m.flipped},
      {"overlapping_pairs", m.overlapping_pairs},
      {"degenerate_uv", m.degenerate_uv},
      {"zero_area_3d", m.zero_area_3d},
      {"stretch_l2", real(m.stretch_l2)},
      {"stretch_linf", real(m.stretch_linf)},
      {"qc_mean", real(m.qc_mean)},
      {"qc_p95", real(m.qc_p95)},
      {"qc_max", real(m.qc_max)},
      {"angle_error_mean_deg", real(m.angle_error_mean_deg)},
      {"area_distortion", real(m.area_distortion)},
      {"area_fraction_outside", real(m.area_fraction_outside)},
      {"uv_area", real(m.uv_area)},
      {"area_3d", real(m.area_3d)},
      {"packing_efficiency", real(m.packing_efficiency)},
      {"fraction_inside", real(m.fraction_inside)},
      {"seam_length", real(m.seam_length)},
      {"seam_normalized", real(m.seam_normalized)},
      {"texels_per_unit", real(m.texels_per_unit)},
      {"texel_density_cv", real(m.texel_density_cv)},
      {"pages", m.pages},
      {"coverage", real(m.coverage)},
      {"gutter_texels", real(m.gutter_texels)},
      {"gutter_capped", m.gutter_capped},
  };
  if (!m.chart_metrics.empty()) {
    auto& details = j["charts_detail"] = nlohmann::json::array();
    for (const auto& c : m.chart_metrics) details.push_back(chart_json(c));
  }
  return j;
}

}  // namespace unfold
