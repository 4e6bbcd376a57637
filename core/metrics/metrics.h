#pragma once
//! UV quality figures with the definitions of ../shared/tools/uvjudge/README.md, so that the service's own
//! report agrees with the independent judge. One atlas = the triangles sharing one UV square (a primitive).

#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "common/result.h"
#include "common/run_context.h"
#include "mesh/mesh.h"

namespace unfold {

//! What the metrics look at: the output geometry of one atlas.
struct UvLayout {
  std::vector<Eigen::Vector3d> positions;  //!< per vertex (object space)
  std::vector<Triangle> triangles;
  std::vector<Eigen::Vector2d> corner_uv;  //!< 3 per triangle, in the triangle's corner order
  //! Per triangle: the page (texture) it lies on; empty = every triangle on page 0. Raster figures
  //! (coverage, gutter) are computed page by page.
  std::vector<std::uint32_t> page;
  bool udim = true;  //!< page p's UVs lie in [p, p+1) x [0, 1] (UDIM tiles); false: every page in [0, 1]^2
};

//! A UvLayout's arrays, not owned: the pipeline measures the arrays it keeps for the output in place (a copy
//! of the 1.4M-triangle armadillo's was 100 MB of fresh pages). The arrays must outlive the view.
struct UvLayoutView {
  std::span<const Eigen::Vector3d> positions;
  std::span<const Triangle> triangles;
  std::span<const Eigen::Vector2d> corner_uv;
  std::span<const std::uint32_t> page;
  bool udim = true;

  UvLayoutView() = default;
  UvLayoutView(std::span<const Eigen::Vector3d> positions_, std::span<const Triangle> triangles_,
               std::span<const Eigen::Vector2d> corner_uv_, std::span<const std::uint32_t> page_ = {},
               bool udim_ = true)
      : positions(positions_), triangles(triangles_), corner_uv(corner_uv_), page(page_), udim(udim_) {}
  UvLayoutView(const UvLayout& l)  // NOLINT(google-explicit-constructor): a layout is measured as it is
      : UvLayoutView(l.positions, l.triangles, l.corner_uv, l.page, l.udim) {}
};

struct MetricsOptions {
  int resolution = 1024;   //!< texel resolution for texel density
  bool overlaps = true;    //!< count overlapping triangle pairs (exact test, the costly part)
  bool per_chart = true;   //!< fill AtlasMetrics::chart_metrics
  std::uint64_t max_pair_tests = 50'000'000;  //!< cap on exact overlap tests (uvjudge's default), then a lower bound
  bool raster = true;  //!< coverage and gutter (a texel raster per page; skipped above kMaxRasterResolution)
};

//! The largest resolution coverage and gutter are computed at: uvjudge's and the contract's. Their raster
//! holds a window of rows per thread (about 3.3 MB at 8192), not the page.
inline constexpr int kMaxRasterResolution = 8192;
//! uvjudge caps the gutter at this many texels.
inline constexpr double kGutterCap = 16.0;

struct ChartMetrics {
  std::uint64_t triangles = 0;
  double area_3d = 0, area_uv = 0;
  double stretch_l2 = 1, stretch_linf = 1;  //!< normalised by the chart alone
  double qc_mean = 1;
  std::uint64_t flipped = 0;
  double texel_density = 0;  //!< texels per unit length at the resolution
  std::uint32_t page = 0;    //!< the page (texture) the chart lies on
};

//! Per-atlas figures, plus the weighted sums needed to combine atlases the way uvjudge's file total does.
struct AtlasMetrics {
  std::uint64_t triangles = 0, charts = 0, flipped = 0, degenerate_uv = 0, zero_area_3d = 0;
  std::uint64_t overlapping_pairs = 0;
  double stretch_l2 = 1, stretch_linf = 1;
  double qc_mean = 1, qc_p95 = 1, qc_max = 1, angle_error_mean_deg = 0;
  double area_distortion = 0;          //!< uvjudge area.meanAbsLogRatio
  double area_fraction_outside = 0;    //!< 3D-area fraction with area ratio outside [0.5, 2]
  double uv_area = 0, area_3d = 0;
  double packing_efficiency = 0;       //!< uv area in the unit square (0 when any UV is outside)
  double fraction_inside = 1;          //!< share of UV vertices inside [0,1]^2
  double seam_length = 0, seam_normalized = 0;
  double texels_per_unit = 0, texel_density_cv = 0;
  std::uint32_t pages = 1;             //!< pages (textures) the atlas uses: 1 + the largest page index
  //! Texel centers covered by a triangle (uvjudge coverage), over every page, divided by pages * resolution^2;
  //! NaN when the raster figures were skipped.
  double coverage = 0;
  std::uint64_t covered_texels = 0;    //!< the numerator of coverage
  //! uvjudge's gutter: the smallest distance (texels) between the centers of texels touched by two different
  //! charts of one page, capped at kGutterCap; NaN with fewer than two charts on every page or when skipped.
  double gutter_texels = 0;
  bool gutter_capped = false;          //!< no two charts came within kGutterCap texels
  std::vector<ChartMetrics> chart_metrics;  //!< per chart, when MetricsOptions::per_chart (lead: renamed from `charts`, which clashed with the count)
  bool overlaps_truncated = false;     //!< max_pair_tests was hit: overlapping_pairs is a lower bound
  // Sums over included triangles (weights = 3D area), for combining atlases.
  double sum_a3_included = 0, sum_l2sq_a3 = 0, sum_qc_a3 = 0, sum_abslog_a3 = 0, sum_angle_a3 = 0;
  double sum_outside_a3 = 0;           //!< 3D area of included triangles with area ratio outside [0.5, 2]
  double sum_a3_uv = 0;                //!< 3D area of the triangles with (finite) UVs
  std::uint64_t uv_vertices = 0, uv_inside = 0;  //!< distinct (vertex, UV) pairs, and those inside [0,1]^2
  int resolution = 1024;               //!< the texel resolution the densities were computed at
  double sum_chart_w = 0, sum_chart_wd = 0, sum_chart_wd2 = 0;  //!< chart density moments (w = chart A3)
  //! (bin, 3D area) of the included triangles' qc, bin = floor(ln qc / kQcBinWidth), sorted by bin: gives the
  //! file total's qc_p95 over several atlases (exact to one bin width).
  std::vector<std::pair<std::uint32_t, double>> qc_histogram;
  static constexpr double kQcBinWidth = 1e-3;
};

Result<AtlasMetrics> measure_atlas(const UvLayoutView& layout, const MetricsOptions& options,
                                   RunContext& run);

//! The file total: counts summed, distortion combined with 3D-area weights, packing efficiency the
//! unweighted mean over atlases (as uvjudge does).
AtlasMetrics combine_atlases(std::span<const AtlasMetrics> atlases);

//! The quality gate of one unfolded chart (positions + triangles + per-vertex UV of that chart).
struct ChartGate {
  std::uint64_t flipped = 0;       //!< triangles with UV orientation opposite to the chart's majority
  std::uint64_t degenerate = 0;    //!< UV triangles with (near) zero area
  bool self_overlap = false;       //!< two triangles of the chart overlap in UV
  double stretch_l2 = 1;
  double qc_mean = 1;              //!< area-weighted mean quasi-conformal ratio (angle distortion)
  bool passed() const { return flipped == 0 && degenerate == 0 && !self_overlap; }
};

ChartGate check_chart(std::span<const Eigen::Vector3d> positions, std::span<const Triangle> triangles,
                      std::span<const Eigen::Vector2d> uv);

}  // namespace unfold
