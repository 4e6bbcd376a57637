#include "preview/uv_layout.h"

#include <algorithm>
#include <array>
#include <cstdlib>
#include <map>
#include <numeric>
#include <string>
#include <tuple>
#include <utility>

#include "io/document.h"

namespace unfold {
namespace {

class DisjointSets {
 public:
  explicit DisjointSets(std::size_t n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), 0u); }
  std::uint32_t find(std::uint32_t x) {
    while (parent_[x] != x) x = parent_[x] = parent_[parent_[x]];
    return x;
  }
  void join(std::uint32_t a, std::uint32_t b) {
    a = find(a);
    b = find(b);
    if (a != b) parent_[std::max(a, b)] = std::min(a, b);
  }

 private:
  std::vector<std::uint32_t> parent_;
};

//! Chart ids 0.. in order of each set's first triangle, offset by `first`.
std::uint32_t number_charts(DisjointSets& sets, std::size_t triangles, std::uint32_t first,
                            std::vector<std::uint32_t>& out) {
  std::map<std::uint32_t, std::uint32_t> ids;
  for (std::size_t t = 0; t < triangles; ++t) {
    const auto [it, added] = ids.emplace(sets.find(static_cast<std::uint32_t>(t)), first + ids.size());
    out.push_back(it->second);
  }
  return static_cast<std::uint32_t>(ids.size());
}

using UvKey = std::pair<double, double>;

//! The attribute TEXCOORD_<uv_set>, or the highest-numbered TEXCOORD when uv_set < 0.
const AttributeData* find_uv_set(const PrimitiveData& primitive, int uv_set) {
  const AttributeData* found = nullptr;
  int best = -1;
  for (const NamedAttribute& attribute : primitive.attributes) {
    if (!attribute.name.starts_with("TEXCOORD_")) continue;
    const int index = std::atoi(attribute.name.c_str() + 9);
    if ((uv_set >= 0 && index == uv_set) || (uv_set < 0 && index > best)) {
      found = &attribute.data;
      best = index;
    }
  }
  return found;
}

}  // namespace

PreviewLayout preview_layout_from_corners(const TriangleMesh& mesh, std::vector<Eigen::Vector2d> corner_uv) {
  const std::size_t n = mesh.triangles.size();
  DisjointSets sets(n);
  // (v0, v1, uv0, uv1) with v0 < v1 -> the first triangle seen with that edge and those UVs
  std::map<std::tuple<VertexIndex, VertexIndex, UvKey, UvKey>, std::uint32_t> edges;
  for (std::size_t t = 0; t < n; ++t)
    for (int c = 0; c < 3; ++c) {
      VertexIndex a = mesh.triangles[t][c];
      VertexIndex b = mesh.triangles[t][(c + 1) % 3];
      UvKey ua{corner_uv[3 * t + c].x(), corner_uv[3 * t + c].y()};
      UvKey ub{corner_uv[3 * t + (c + 1) % 3].x(), corner_uv[3 * t + (c + 1) % 3].y()};
      if (b < a) {
        std::swap(a, b);
        std::swap(ua, ub);
      }
      const auto [it, added] = edges.emplace(std::make_tuple(a, b, ua, ub), static_cast<std::uint32_t>(t));
      if (!added) sets.join(it->second, static_cast<std::uint32_t>(t));
    }
  PreviewLayout layout;
  layout.corner_uv = std::move(corner_uv);
  layout.charts = number_charts(sets, n, 0, layout.chart);
  return layout;
}

Result<PreviewLayout> preview_layout(const Scene& scene, const PreviewLayoutOptions& options) {
  if (!scene.document || scene.document->primitives.size() != scene.primitives.size())
    return fail(Errc::internal, "the scene has no document to read UVs from");
  if (options.primitive >= static_cast<int>(scene.primitives.size()))
    return fail(Errc::invalid_argument, "there is no primitive " + std::to_string(options.primitive) +
                                            " (the model has " + std::to_string(scene.primitives.size()) +
                                            ")");
  PreviewLayout layout;
  for (std::size_t p = 0; p < scene.primitives.size(); ++p) {
    if (options.primitive >= 0 && static_cast<std::size_t>(options.primitive) != p) continue;
    const int uv_set = p < options.uv_sets.size() ? options.uv_sets[p] : -1;
    const TriangleMesh& mesh = scene.primitives[p].mesh_data;
    const AttributeData* uv = find_uv_set(scene.document->primitives[p], uv_set);
    const std::string where = "primitive " + std::to_string(p);
    if (!uv) return fail(Errc::unprocessable, where + " has no such UV set");
    if (uv->count != mesh.positions.size() || uv->components != 2)
      return fail(Errc::unprocessable, where + ": its UVs do not match its vertices");
    DisjointSets vertices(mesh.positions.size());
    for (const Triangle& triangle : mesh.triangles) {
      vertices.join(triangle[0], triangle[1]);
      vertices.join(triangle[0], triangle[2]);
    }
    // A triangle's set is its first vertex's; renumber through triangle indices.
    DisjointSets triangles(mesh.triangles.size());
    std::map<std::uint32_t, std::uint32_t> first_triangle;
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
      const auto [it, added] =
          first_triangle.emplace(vertices.find(mesh.triangles[t][0]), static_cast<std::uint32_t>(t));
      if (!added) triangles.join(it->second, static_cast<std::uint32_t>(t));
      for (const VertexIndex v : mesh.triangles[t])
        layout.corner_uv.emplace_back(uv->value(v, 0), uv->value(v, 1));
    }
    layout.charts += number_charts(triangles, mesh.triangles.size(), layout.charts, layout.chart);
  }
  return layout;
}

}  // namespace unfold
