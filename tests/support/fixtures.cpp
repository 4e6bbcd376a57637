#include "support/fixtures.h"

#include <cmath>
#include <numbers>

namespace unfold::fixtures {
namespace {

// Adds the two triangles of quad (a, b, c, d), CCW.
void add_quad(TriangleMesh& mesh, VertexIndex a, VertexIndex b, VertexIndex c, VertexIndex d) {
  mesh.triangles.push_back({a, b, c});
  mesh.triangles.push_back({a, c, d});
}

// A grid of (n+1) x (m+1) vertices from a parametric function, quads CCW in (s, t).
template <class F>
TriangleMesh parametric_grid(int n, int m, F f) {
  TriangleMesh mesh;
  for (int j = 0; j <= m; ++j)
    for (int i = 0; i <= n; ++i) mesh.positions.push_back(f(double(i) / n, double(j) / m));
  auto id = [n](int i, int j) { return VertexIndex(j * (n + 1) + i); };
  for (int j = 0; j < m; ++j)
    for (int i = 0; i < n; ++i) add_quad(mesh, id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
  return mesh;
}

}  // namespace

TriangleMesh grid_plane(int n, int m, double w, double h) {
  return parametric_grid(n, m, [&](double s, double t) { return Eigen::Vector3d(s * w, t * h, 0.0); });
}

TriangleMesh flat_ring(int n, int hole) {
  TriangleMesh mesh = grid_plane(n, n);
  const double lo = 0.5 * (n - hole) / n, hi = 1.0 - lo;
  std::erase_if(mesh.triangles, [&](const Triangle& t) {
    const Eigen::Vector3d c = (mesh.positions[t[0]] + mesh.positions[t[1]] + mesh.positions[t[2]]) / 3.0;
    return c.x() > lo && c.x() < hi && c.y() > lo && c.y() < hi;
  });
  return mesh;
}

TriangleMesh cylinder_patch(int n, int m, double r, double angle, double h) {
  return parametric_grid(n, m, [&](double s, double t) {
    return Eigen::Vector3d(r * std::cos(s * angle), r * std::sin(s * angle), t * h);
  });
}

TriangleMesh cube(int n) {
  TriangleMesh mesh;
  // Six faces as (origin, u axis, v axis) with u x v pointing outwards; vertices welded afterwards by key.
  const Eigen::Vector3d o[6] = {{-1, -1, 1}, {1, -1, -1}, {-1, -1, -1}, {-1, 1, 1}, {1, -1, 1}, {-1, -1, -1}};
  const Eigen::Vector3d u[6] = {{2, 0, 0}, {-2, 0, 0}, {0, 0, 2}, {2, 0, 0}, {0, 0, -2}, {2, 0, 0}};
  const Eigen::Vector3d v[6] = {{0, 2, 0}, {0, 2, 0}, {0, 2, 0}, {0, 0, -2}, {0, 2, 0}, {0, 0, 2}};
  auto find_or_add = [&](const Eigen::Vector3d& p) {
    for (VertexIndex k = 0; k < mesh.positions.size(); ++k)
      if ((mesh.positions[k] - p).squaredNorm() < 1e-18) return k;
    mesh.positions.push_back(p);
    return VertexIndex(mesh.positions.size() - 1);
  };
  for (int f = 0; f < 6; ++f) {
    std::vector<VertexIndex> ids;
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i) ids.push_back(find_or_add(o[f] + u[f] * (double(i) / n) + v[f] * (double(j) / n)));
    auto id = [&](int i, int j) { return ids[j * (n + 1) + i]; };
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) add_quad(mesh, id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
  }
  return mesh;
}

TriangleMesh uv_sphere(int rings, int segments, double r) {
  TriangleMesh mesh;
  const double pi = std::numbers::pi;
  mesh.positions.push_back({0, 0, r});  // north pole
  for (int j = 1; j < rings; ++j)
    for (int i = 0; i < segments; ++i) {
      double theta = pi * j / rings, phi = 2 * pi * i / segments;
      mesh.positions.push_back({r * std::sin(theta) * std::cos(phi), r * std::sin(theta) * std::sin(phi),
                                r * std::cos(theta)});
    }
  mesh.positions.push_back({0, 0, -r});  // south pole
  const VertexIndex south = VertexIndex(mesh.positions.size() - 1);
  auto id = [&](int j, int i) { return VertexIndex(1 + (j - 1) * segments + (i % segments)); };
  for (int i = 0; i < segments; ++i) mesh.triangles.push_back({0, id(1, i), id(1, i + 1)});
  for (int j = 1; j + 1 < rings; ++j)
    for (int i = 0; i < segments; ++i) add_quad(mesh, id(j, i), id(j + 1, i), id(j + 1, i + 1), id(j, i + 1));
  for (int i = 0; i < segments; ++i) mesh.triangles.push_back({south, id(rings - 1, i + 1), id(rings - 1, i)});
  return mesh;
}

TriangleMesh torus(int n, int m, double R, double r) {
  TriangleMesh mesh;
  const double pi = std::numbers::pi;
  for (int j = 0; j < m; ++j)
    for (int i = 0; i < n; ++i) {
      double a = 2 * pi * i / n, b = 2 * pi * j / m;
      mesh.positions.push_back({(R + r * std::cos(b)) * std::cos(a), (R + r * std::cos(b)) * std::sin(a),
                                r * std::sin(b)});
    }
  auto id = [&](int i, int j) { return VertexIndex((j % m) * n + (i % n)); };
  for (int j = 0; j < m; ++j)
    for (int i = 0; i < n; ++i) add_quad(mesh, id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
  return mesh;
}

TriangleMesh hemisphere(int rings, int segments) {
  TriangleMesh mesh;
  const double pi = std::numbers::pi;
  mesh.positions.push_back({0, 0, 1});
  for (int j = 1; j <= rings; ++j)
    for (int i = 0; i < segments; ++i) {
      double theta = 0.5 * pi * j / rings, phi = 2 * pi * i / segments;
      mesh.positions.push_back({std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)});
    }
  auto id = [&](int j, int i) { return VertexIndex(1 + (j - 1) * segments + (i % segments)); };
  for (int i = 0; i < segments; ++i) mesh.triangles.push_back({0, id(1, i), id(1, i + 1)});
  for (int j = 1; j < rings; ++j)
    for (int i = 0; i < segments; ++i) add_quad(mesh, id(j, i), id(j + 1, i), id(j + 1, i + 1), id(j, i + 1));
  return mesh;
}

}  // namespace unfold::fixtures

namespace unfold::fixtures {

TriangleMesh separate_quads(std::size_t count) {
  TriangleMesh mesh;
  const auto side = static_cast<std::size_t>(std::ceil(std::sqrt(double(count))));
  for (std::size_t q = 0; q < count; ++q) {
    // Unit-ish squares on a grid, 2 units apart, each tilted and sized a little differently.
    const double x = 2.0 * double(q % side), y = 2.0 * double(q / side), s = 0.5 + 0.5 * double(q % 7) / 7.0;
    const double z = 0.1 * double(q % 5);
    const auto base = VertexIndex(mesh.positions.size());
    mesh.positions.push_back({x, y, z});
    mesh.positions.push_back({x + s, y, z});
    mesh.positions.push_back({x + s, y + s, z + 0.3 * s});
    mesh.positions.push_back({x, y + s, z + 0.3 * s});
    add_quad(mesh, base, base + 1, base + 2, base + 3);
  }
  return mesh;
}

}  // namespace unfold::fixtures
