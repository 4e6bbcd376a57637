//! combine_atlases: uvjudge's file `total` from per-atlas figures (lib/judge.mjs combineDistortion and the
//! packing / density totals): counts summed, each atlas normalised by itself, weights = 3D area.

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "metrics/metrics.h"

namespace unfold {
namespace {

void add_counts(const AtlasMetrics& a, AtlasMetrics& t) {
  t.triangles += a.triangles, t.charts += a.charts, t.flipped += a.flipped;
  t.degenerate_uv += a.degenerate_uv, t.zero_area_3d += a.zero_area_3d;
  t.overlapping_pairs += a.overlapping_pairs;
  t.overlaps_truncated = t.overlaps_truncated || a.overlaps_truncated;
  t.uv_area += a.uv_area, t.area_3d += a.area_3d, t.sum_a3_uv += a.sum_a3_uv;
  t.seam_length += a.seam_length;
  t.uv_vertices += a.uv_vertices, t.uv_inside += a.uv_inside;
  t.sum_a3_included += a.sum_a3_included, t.sum_l2sq_a3 += a.sum_l2sq_a3, t.sum_qc_a3 += a.sum_qc_a3;
  t.sum_abslog_a3 += a.sum_abslog_a3, t.sum_angle_a3 += a.sum_angle_a3, t.sum_outside_a3 += a.sum_outside_a3;
  t.sum_chart_w += a.sum_chart_w, t.sum_chart_wd += a.sum_chart_wd, t.sum_chart_wd2 += a.sum_chart_wd2;
  if (a.sum_a3_included > 0) {
    t.stretch_linf = std::max(t.stretch_linf, a.stretch_linf);
    t.qc_max = std::max(t.qc_max, a.qc_max);
  }
}

double qc_p95_of(const std::map<std::uint32_t, double>& histogram, double total) {
  double acc = 0;
  std::uint32_t bin = 0;
  for (const auto& [b, w] : histogram) {
    acc += w;
    bin = b;
    if (acc >= 0.95 * total) break;
  }
  if (bin == kNone - 1) return INFINITY;
  return std::exp((bin + 1) * AtlasMetrics::kQcBinWidth);  // the bin's upper edge: within one bin width
}

void distortion_totals(std::span<const AtlasMetrics> atlases, AtlasMetrics& t) {
  const double w = t.sum_a3_included;
  if (!(w > 0)) return;
  t.stretch_l2 = std::sqrt(t.sum_l2sq_a3 / w);
  t.qc_mean = t.sum_qc_a3 / w;
  t.angle_error_mean_deg = t.sum_angle_a3 / w;
  t.area_distortion = t.sum_abslog_a3 / w;
  t.area_fraction_outside = t.sum_outside_a3 / w;
  std::map<std::uint32_t, double> histogram;
  for (const auto& a : atlases)
    for (const auto& [bin, weight] : a.qc_histogram) histogram[bin] += weight;
  t.qc_p95 = qc_p95_of(histogram, w);
  for (const auto& [bin, weight] : histogram) t.qc_histogram.emplace_back(bin, weight);
}

void packing_totals(std::span<const AtlasMetrics> atlases, AtlasMetrics& t) {
  t.fraction_inside = t.uv_vertices ? static_cast<double>(t.uv_inside) / t.uv_vertices : 1.0;
  double sum = 0;
  int groups = 0;
  bool all_inside = true;
  for (const auto& a : atlases) {
    if (a.uv_vertices == 0) continue;
    ++groups;
    sum += a.packing_efficiency;
    all_inside = all_inside && a.uv_inside == a.uv_vertices;
  }
  t.packing_efficiency = groups > 0 && all_inside ? sum / groups : 0.0;
  // Raster figures as uvjudge's file total: coverage the mean over atlases, gutter the minimum; pages summed.
  double coverage = 0;
  int measured = 0;
  t.pages = 0;
  t.gutter_texels = std::numeric_limits<double>::quiet_NaN();
  for (const auto& a : atlases) {
    t.pages += a.pages;
    t.covered_texels += a.covered_texels;
    if (std::isfinite(a.coverage)) coverage += a.coverage, ++measured;
    if (std::isfinite(a.gutter_texels) && !(a.gutter_texels >= t.gutter_texels)) {
      t.gutter_texels = a.gutter_texels;
      t.gutter_capped = a.gutter_capped;
    }
  }
  t.coverage = measured > 0 ? coverage / measured : std::numeric_limits<double>::quiet_NaN();
}

void density_totals(AtlasMetrics& t) {
  t.seam_normalized = t.sum_a3_uv > 0 ? t.seam_length / std::sqrt(t.sum_a3_uv) : 0.0;
  t.texels_per_unit = t.sum_a3_uv > 0 ? t.resolution * std::sqrt(t.uv_area / t.sum_a3_uv) : 0.0;
  if (!(t.sum_chart_w > 0)) return;
  const double mean = t.sum_chart_wd / t.sum_chart_w;
  const double var = std::max(0.0, t.sum_chart_wd2 / t.sum_chart_w - mean * mean);
  t.texel_density_cv = mean > 0 ? std::sqrt(var) / mean : 0.0;
}

}  // namespace

AtlasMetrics combine_atlases(std::span<const AtlasMetrics> atlases) {
  if (atlases.size() == 1) {
    AtlasMetrics only = atlases[0];
    only.chart_metrics.clear();
    return only;
  }
  AtlasMetrics t;
  t.stretch_linf = 0, t.qc_max = 0;
  for (const auto& a : atlases) add_counts(a, t);
  if (!(t.sum_a3_included > 0)) t.stretch_linf = 1, t.qc_max = 1;
  if (!atlases.empty()) t.resolution = atlases[0].resolution;
  distortion_totals(atlases, t);
  packing_totals(atlases, t);
  density_totals(t);
  return t;
}

}  // namespace unfold
