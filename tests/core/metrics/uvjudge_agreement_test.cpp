//! Agreement with the independent judge: layouts written as OBJ (v/vt/f, which uvjudge reads exactly as
//! doubles) and judged by `node uvjudge.mjs --json -`; skipped when node or uvjudge is absent.

#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>
#include <tuple>

#include "layouts.h"
#include "metrics/metrics.h"
#include "support/corpus.h"
#include "support/fixtures.h"

namespace unfold {
namespace {

//! One `vt` per distinct UV value, so that uvjudge's (v, vt) vertices are our distinct (vertex, UV) pairs.
void write_obj(const UvLayout& l, const std::filesystem::path& path) {
  std::ofstream out(path);
  char line[160];
  for (const auto& p : l.positions) {
    std::snprintf(line, sizeof line, "v %.17g %.17g %.17g\n", p.x(), p.y(), p.z());
    out << line;
  }
  std::map<std::pair<double, double>, std::size_t> vt;
  std::vector<std::size_t> corner_vt;
  for (const auto& uv : l.corner_uv) {
    auto [it, added] = vt.try_emplace({uv.x(), uv.y()}, vt.size() + 1);
    if (added) {
      std::snprintf(line, sizeof line, "vt %.17g %.17g\n", uv.x(), uv.y());
      out << line;
    }
    corner_vt.push_back(it->second);
  }
  for (std::size_t t = 0; t < l.triangles.size(); ++t) {
    out << "f";
    for (int k = 0; k < 3; ++k) out << ' ' << l.triangles[t][k] + 1 << '/' << corner_vt[3 * t + k];
    out << '\n';
  }
}

std::optional<nlohmann::json> judge(const UvLayout& l, const std::string& name) {
  const auto tool = corpus::uvjudge();
  if (!tool) return std::nullopt;
  const auto path = std::filesystem::temp_directory_path() /
                    ("unfold_metrics_" + std::to_string(::getpid()) + "_" + name + ".obj");
  write_obj(l, path);
  const std::string cmd =
      "node '" + tool->string() + "' '" + path.string() + "' --json - --no-validate 2>/dev/null";
  std::string text;
  if (FILE* pipe = ::popen(cmd.c_str(), "r")) {
    char buf[65536];
    for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, pipe)) > 0;) text.append(buf, n);
    ::pclose(pipe);
  }
  std::filesystem::remove(path);
  auto j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded()) return nlohmann::json();
  return j;
}

double num(const nlohmann::json& j, double if_null = 0.0) {
  return j.is_number() ? j.get<double>() : if_null;
}

void expect_close(double ours, double theirs, const char* what) {
  EXPECT_NEAR(ours, theirs, 1e-7 * std::max(1.0, std::abs(theirs))) << what;
}

void expect_agreement(const UvLayout& layout, const std::string& name) {
  const auto report = judge(layout, name);
  if (!report) GTEST_SKIP() << "uvjudge or node not available";
  ASSERT_TRUE(report->contains("total")) << "uvjudge produced no report for " << name;
  const auto& t = (*report)["total"];
  std::printf("  uvjudge %s: %s\n", name.c_str(), (*report)["summary"].get<std::string>().c_str());
  RunContext run;
  const auto m = measure_atlas(layout, {}, run);
  ASSERT_TRUE(m.has_value());
  EXPECT_EQ(m->triangles, t["triangles"].get<std::uint64_t>());
  EXPECT_EQ(m->charts, t["charts"].get<std::uint64_t>());
  EXPECT_EQ(m->flipped, t["flips"]["count"].get<std::uint64_t>());
  EXPECT_EQ(m->overlapping_pairs, t["overlaps"]["pairs"].get<std::uint64_t>());
  EXPECT_EQ(m->degenerate_uv, t["degenerateUV"].get<std::uint64_t>());
  EXPECT_EQ(m->zero_area_3d, t["zeroArea3D"].get<std::uint64_t>());
  EXPECT_EQ(m->uv_vertices, t["packing"]["uvVertices"].get<std::uint64_t>());
  EXPECT_EQ(m->uv_inside, t["packing"]["inside"].get<std::uint64_t>());
  expect_close(m->stretch_l2, num(t["stretch"]["L2"], 1), "L2");
  expect_close(m->stretch_linf, num(t["stretch"]["Linf"], 1), "Linf");
  expect_close(m->qc_mean, num(t["angle"]["qcMean"], 1), "qcMean");
  expect_close(m->qc_p95, num(t["angle"]["qcP95"], 1), "qcP95");
  expect_close(m->qc_max, num(t["angle"]["qcMax"], 1), "qcMax");
  expect_close(m->angle_error_mean_deg, num(t["angle"]["angleErrorMeanDeg"]), "angleErrorMeanDeg");
  expect_close(m->area_distortion, num(t["area"]["meanAbsLogRatio"]), "meanAbsLogRatio");
  expect_close(m->area_fraction_outside, num(t["area"]["fractionOutside"]), "fractionOutside");
  expect_close(m->uv_area, num(t["areaUV"]), "areaUV");
  expect_close(m->area_3d, num(t["area3D"]), "area3D");
  expect_close(m->packing_efficiency, num(t["packing"]["efficiencyUnitSquare"]), "efficiencyUnitSquare");
  expect_close(m->fraction_inside, num(t["packing"]["fractionInside"], 1), "fractionInside");
  expect_close(m->seam_length, num(t["seams"]["length"]), "seams.length");
  expect_close(m->seam_normalized, num(t["seams"]["normalized"]), "seams.normalized");
  expect_close(m->texels_per_unit, num(t["texelDensity"]["texelsPerUnit"]), "texelsPerUnit");
  expect_close(m->texel_density_cv, num(t["texelDensity"]["chartCV"]), "chartCV");
  // Raster figures: coverage counts centers (uvjudge's top-left rule may drop a center exactly on an outer
  // edge that our closed test keeps), the gutter is exact.
  EXPECT_EQ(m->pages, 1u);
  EXPECT_NEAR(m->coverage, num(t["packing"]["coverage"]), 2e-4) << "coverage";
  if (t["gutter"].is_object() && t["gutter"]["texels"].is_number()) {
    EXPECT_NEAR(m->gutter_texels, t["gutter"]["texels"].get<double>(), 1e-9) << "gutter";
    EXPECT_EQ(m->gutter_capped, t["gutter"]["capped"].get<bool>());
  } else {
    EXPECT_TRUE(std::isnan(m->gutter_texels)) << "gutter: uvjudge has none";
  }
}

Eigen::Vector2d planar(const Eigen::Vector3d& p) { return {0.5 + 0.45 * p.x(), 0.5 + 0.45 * p.y()}; }

TEST(UvjudgeAgreement, PlanarProjectionOfASphere) {
  // front and back hemispheres land on each other: many overlaps, flips, near-degenerate equator triangles
  expect_agreement(test_layouts::mapped(fixtures::uv_sphere(12, 24), planar), "sphere_planar");
}

TEST(UvjudgeAgreement, UnrolledCylinderPatch) {
  const double r = 0.7, angle = 2.0;
  const auto mesh = fixtures::cylinder_patch(16, 8, r, angle, 1.0);
  expect_agreement(test_layouts::mapped(mesh,
                                        [&](const Eigen::Vector3d& p) {
                                          return Eigen::Vector2d(0.3 * std::atan2(p.y(), p.x()) * r + 0.4,
                                                                 0.3 * p.z() + 0.1);
                                        }),
                   "cylinder");
}

TEST(UvjudgeAgreement, TorusAngles) {
  // (angle, angle) UVs of a closed torus: wrap-around triangles make flips, overlaps and seams.
  const auto mesh = fixtures::torus(24, 12);
  expect_agreement(test_layouts::mapped(mesh,
                                        [](const Eigen::Vector3d& p) {
                                          const double u = std::atan2(p.y(), p.x());
                                          const double ring = std::hypot(p.x(), p.y()) - 1.0;
                                          return Eigen::Vector2d(0.5 + u / (2 * std::numbers::pi),
                                                                 0.5 + std::atan2(p.z(), ring) / 6.0);
                                        }),
                   "torus");
}

TEST(UvjudgeAgreement, PerTriangleChartsOfAHemisphere) {
  const auto mesh = fixtures::hemisphere(6, 16);
  UvLayout l{mesh.positions, mesh.triangles, {}};
  const int per_row = static_cast<int>(std::ceil(std::sqrt(double(mesh.triangles.size()))));
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const Eigen::Vector2d cell(double(t % per_row) / per_row, double(t / per_row) / per_row);
    const auto& tri = mesh.triangles[t];
    const Eigen::Vector3d e1 = mesh.positions[tri[1]] - mesh.positions[tri[0]];
    const Eigen::Vector3d e2 = mesh.positions[tri[2]] - mesh.positions[tri[0]];
    const Eigen::Vector3d x = e1.normalized(), y = e1.cross(e2).cross(e1).normalized();
    const double s = 0.6 / per_row / std::max(e1.norm(), e2.norm());  // (t % 3 == 0: stretched in u)
    const double su = t % 3 == 0 ? 1.7 * s : s;
    for (const auto& e : {Eigen::Vector3d::Zero().eval(), e1, e2})
      l.corner_uv.push_back(cell + Eigen::Vector2d(su * e.dot(x), s * e.dot(y)) +
                            Eigen::Vector2d(0.1, 0.1) / per_row);
  }
  expect_agreement(l, "hemisphere_per_triangle");
}

}  // namespace
}  // namespace unfold
