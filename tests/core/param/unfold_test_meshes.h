#pragma once
// Meshes and measures shared by the tests of the parameterization methods: charts from fixtures,
// strongly jittered and spiky discs, signed UV areas, an independent L2 stretch and conformal energy.

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "io/scene.h"
#include "mesh/chart.h"
#include "mesh/topology.h"
#include "segment/segment.h"
#include "support/corpus.h"
#include "support/fixtures.h"

namespace unfold::test_meshes {

inline Chart to_chart(const TriangleMesh& mesh) {
  Chart c;
  c.positions = mesh.positions;
  c.triangles = mesh.triangles;
  for (VertexIndex v = 0; v < mesh.positions.size(); ++v) c.to_mesh_vertex.push_back(v);
  for (FaceIndex f = 0; f < mesh.triangles.size(); ++f) c.to_mesh_face.push_back(f);
  return c;
}

//! A deterministic value in [-1, 1) from an integer (splitmix64).
inline double hash_unit(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  x ^= x >> 31;
  return static_cast<double>(x >> 11) / 4503599627370496.0 - 1.0;
}

inline bool on_unit_square_border(const Eigen::Vector3d& p) {
  return p.x() < 1e-12 || p.x() > 1.0 - 1e-12 || p.y() < 1e-12 || p.y() > 1.0 - 1e-12;
}

//! grid_plane over [0,1]^2 with interior vertices moved by up to `in_plane` cells in x and y and by up to
//! `height` in z: with in_plane > 0.5 the 3D triangles fold over and become needles.
inline TriangleMesh jittered_grid(int n, double in_plane, double height) {
  TriangleMesh mesh = fixtures::grid_plane(n, n);
  for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
    Eigen::Vector3d& p = mesh.positions[v];
    if (on_unit_square_border(p)) continue;
    p.x() += in_plane / n * hash_unit(3 * v);
    p.y() += in_plane / n * hash_unit(3 * v + 1);
    p.z() += height * hash_unit(3 * v + 2);
  }
  return mesh;
}

//! The hemisphere with every non-equator vertex moved by up to `amount` (of the radius) in each direction.
inline TriangleMesh jittered_hemisphere(int rings, int segments, double amount) {
  TriangleMesh mesh = fixtures::hemisphere(rings, segments);
  for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
    Eigen::Vector3d& p = mesh.positions[v];
    if (std::abs(p.z()) < 1e-9) continue;
    p += amount * Eigen::Vector3d(hash_unit(3 * v), hash_unit(3 * v + 1), hash_unit(3 * v + 2));
  }
  return mesh;
}

//! A flat grid with every `every`-th interior vertex raised into a spike `height` tall (a bed of nails).
inline TriangleMesh spiky_disc(int n, int every, double height) {
  TriangleMesh mesh = fixtures::grid_plane(n, n);
  for (std::size_t v = 0; v < mesh.positions.size(); ++v)
    if (!on_unit_square_border(mesh.positions[v]) && v % every == 0) mesh.positions[v].z() = height;
  return mesh;
}

inline double signed_area(const std::vector<Eigen::Vector2d>& uv, const Triangle& t) {
  const Eigen::Vector2d a = uv[t[1]] - uv[t[0]], b = uv[t[2]] - uv[t[0]];
  return 0.5 * (a.x() * b.y() - a.y() * b.x());
}

inline double area3(const Chart& c, const Triangle& t) {
  return 0.5 * (c.positions[t[1]] - c.positions[t[0]]).cross(c.positions[t[2]] - c.positions[t[0]]).norm();
}

//! Triangles whose UV signed area is not positive (the chart's triangles are counter-clockwise).
inline int count_flipped(const Chart& c, const std::vector<Eigen::Vector2d>& uv) {
  int flipped = 0;
  for (const Triangle& t : c.triangles) flipped += !(signed_area(uv, t) > 0.0);
  return flipped;
}

//! Sander's L2 stretch with the UVs normalised so that the UV area equals the 3D area (uvjudge's definition).
inline double l2_stretch(const Chart& c, const std::vector<Eigen::Vector2d>& uv) {
  double sum_a2 = 0.0, sum_a3 = 0.0, sum = 0.0;
  for (const Triangle& t : c.triangles) {
    const Eigen::Vector2d &q1 = uv[t[0]], &q2 = uv[t[1]], &q3 = uv[t[2]];
    const Eigen::Vector3d &p1 = c.positions[t[0]], &p2 = c.positions[t[1]], &p3 = c.positions[t[2]];
    const double a2 = signed_area(uv, t), a3 = area3(c, t);
    const Eigen::Vector3d ss =
        (p1 * (q2.y() - q3.y()) + p2 * (q3.y() - q1.y()) + p3 * (q1.y() - q2.y())) / (2 * a2);
    const Eigen::Vector3d st =
        (p1 * (q3.x() - q2.x()) + p2 * (q1.x() - q3.x()) + p3 * (q2.x() - q1.x())) / (2 * a2);
    const double a = ss.dot(ss), cc = st.dot(st);
    sum += 0.5 * (a + cc) * a3;
    sum_a2 += std::abs(a2);
    sum_a3 += a3;
  }
  return std::sqrt(sum / sum_a3 * (sum_a2 / sum_a3));
}

//! E_C = E_D - A from the Cauchy-Riemann residual in each triangle's own orthonormal frame.
inline double conformal_energy(const Chart& c, const std::vector<Eigen::Vector2d>& uv) {
  double e = 0.0;
  for (const Triangle& t : c.triangles) {
    const Eigen::Vector3d e1 = c.positions[t[1]] - c.positions[t[0]],
                          e2 = c.positions[t[2]] - c.positions[t[0]];
    const Eigen::Vector3d x = e1.normalized(), y = e1.cross(e2).cross(e1).normalized();
    Eigen::Matrix2d local;
    local << e1.dot(x), e2.dot(x), e1.dot(y), e2.dot(y);
    Eigen::Matrix2d image;
    image.col(0) = uv[t[1]] - uv[t[0]];
    image.col(1) = uv[t[2]] - uv[t[0]];
    const Eigen::Matrix2d j = image * local.inverse();
    const double r1 = j(0, 0) - j(1, 1), r2 = j(0, 1) + j(1, 0);
    e += area3(c, t) * 0.5 * (r1 * r1 + r2 * r2);
  }
  return e;
}

//! Max relative deviation of UV edge lengths from `scale` times the 3D ones.
inline double edge_length_error(const Chart& c, const std::vector<Eigen::Vector2d>& uv, double scale = 1.0) {
  double worst = 0.0;
  for (const Triangle& t : c.triangles)
    for (int k = 0; k < 3; ++k) {
      const VertexIndex i = t[k], j = t[(k + 1) % 3];
      const double l3 = (c.positions[i] - c.positions[j]).norm();
      worst = std::max(worst, std::abs((uv[i] - uv[j]).norm() - scale * l3) / (scale * l3));
    }
  return worst;
}

//! grid_plane(n, n) with the quad at its centre removed: an annulus, not a disc.
inline TriangleMesh annulus(int n) {
  TriangleMesh mesh = fixtures::grid_plane(n, n);
  std::vector<Triangle> kept;
  for (const Triangle& t : mesh.triangles) {
    Eigen::Vector3d c = (mesh.positions[t[0]] + mesh.positions[t[1]] + mesh.positions[t[2]]) / 3.0;
    if (std::abs(c.x() - 0.5) < 0.5 / n && std::abs(c.y() - 0.5) < 0.5 / n) continue;
    kept.push_back(t);
  }
  mesh.triangles = kept;
  return mesh;
}

//! grid_plane over [0,2]x[0,1] with interior vertices moved by up to 20 % of a cell.
inline TriangleMesh jittered_plane(int n, int m) {
  TriangleMesh mesh = fixtures::grid_plane(n, m, 2.0, 1.0);
  const double dx = 2.0 / n, dy = 1.0 / m;
  for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
    Eigen::Vector3d& p = mesh.positions[v];
    if (p.x() < 1e-12 || p.x() > 2.0 - 1e-12 || p.y() < 1e-12 || p.y() > 1.0 - 1e-12) continue;
    p.x() += 0.2 * dx * hash_unit(2 * v);
    p.y() += 0.2 * dy * hash_unit(2 * v + 1);
  }
  return mesh;
}

//! uvjudge's area.meanAbsLogRatio: sum |ln r| A3 / sum A3, r = (|A2| / sum |A2|) / (A3 / sum A3).
inline double mean_abs_log_area_ratio(const Chart& c, const std::vector<Eigen::Vector2d>& uv) {
  double sum2 = 0.0, sum3 = 0.0;
  for (const Triangle& t : c.triangles) sum2 += std::abs(signed_area(uv, t)), sum3 += area3(c, t);
  double acc = 0.0;
  for (const Triangle& t : c.triangles) {
    const double r = (std::abs(signed_area(uv, t)) / sum2) / (area3(c, t) / sum3);
    acc += std::abs(std::log(r)) * area3(c, t);
  }
  return acc / sum3;
}

//! The whole (non-degenerate part of a) single-primitive corpus mesh as one chart, or nullopt when it is not
//! a disc.
inline std::optional<Chart> corpus_disc(const std::string& relative_path) {
  const std::vector<std::uint8_t> bytes = corpus::read(relative_path);
  auto scene = read_scene(bytes, {});
  if (!scene || scene->primitives.size() != 1) return std::nullopt;
  RunContext run;
  auto topology = build_topology(scene->primitives[0].mesh_data, run);
  if (!topology) return std::nullopt;
  std::vector<FaceIndex> faces;
  for (FaceIndex f = 0; f < topology->faces.size(); ++f)
    if (!topology->degenerate[f]) faces.push_back(f);
  if (!is_disc(*topology, faces)) return std::nullopt;
  return make_chart(*topology, faces);
}

}  // namespace unfold::test_meshes
