//! pack_primitives: the packing half of an atlas (atlas_builder.h), shared by one or many primitives.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <string>
#include <vector>

#include "pack/pack.h"
#include "pipeline/atlas_builder.h"

namespace unfold {
namespace {

//! Where one member's charts start in the packed list.
struct MemberRange {
  std::size_t first = 0, count = 0;
};

//! The packed UV of vertex `local` of chart `flat`, packed as chart k (glTF v axis pointing down), shifted by
//! `offset` in u (its page's index with pages "udim").
Eigen::Vector2d packed_uv(const UnfoldedPrimitive& member, const FlatChart& flat, const PackResult& packed,
                          std::size_t k, VertexIndex local, double offset) {
  Eigen::Vector2d uv = packed.placements[k].apply(member.world_scale * flat.uv.uv[local], packed.scale);
  uv.y() = 1.0 - uv.y();
  uv.x() += offset;
  return uv;
}

std::uint32_t page_of(const PackResult& packed, std::size_t k) {
  return packed.page.empty() ? 0 : packed.page[k];
}

double page_offset(const PackOptions& options, std::uint32_t page) {
  return options.pages == PageLayout::udim ? static_cast<double>(page) : 0.0;
}

// Writes the packed chart UVs to the corners of their faces. Each face is in one chart, so the charts are
// written at once on the run's executor (the 1.4M-triangle armadillo's 4.2M corners took 0.2 s on one
// thread).
void assign_corner_uvs(const UnfoldedPrimitive& member, const std::vector<FlatChart>& charts,
                       const PackResult& packed, MemberRange range, const PackOptions& options,
                       PrimitiveAtlas& out, const RunContext& run) {
  const Topology& topology = member.topology;
  run.executor().parallel_for(range.count, [&](std::size_t c) {
    const std::size_t k = range.first + c;
    const Chart& chart = charts[c].chart;
    const std::uint32_t page = page_of(packed, k);
    const double offset = page_offset(options, page);
    for (std::size_t t = 0; t < chart.triangles.size(); ++t) {
      const FaceIndex face = chart.to_mesh_face[t];
      out.page[face] = page;
      for (int j = 0; j < 3; ++j) {
        const VertexIndex local = chart.triangles[t][j];
        const Eigen::Vector2d uv = packed_uv(member, charts[c], packed, k, local, offset);
        // Chart corners follow the face's corner order; match by welded vertex to be independent of it.
        for (int i = 0; i < 3; ++i)
          if (topology.faces[face][i] == chart.to_mesh_vertex[local]) out.uv.corner_uv[3 * face + i] = uv;
      }
    }
  });
}

//! Per welded vertex, the UV and page of its first corner in the charts' order (NaN when it is in no chart):
//! where the corners of a degenerate face next to it go.
void first_vertex_uvs(const UnfoldedPrimitive& member, const std::vector<FlatChart>& charts,
                      const PackResult& packed, MemberRange range, const PackOptions& options,
                      std::vector<Eigen::Vector2d>& vertex_uv, std::vector<std::uint32_t>& vertex_page) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  vertex_uv.assign(member.topology.positions.size(), Eigen::Vector2d(nan, nan));
  vertex_page.assign(member.topology.positions.size(), 0);
  for (std::size_t c = 0; c < range.count; ++c) {
    const std::size_t k = range.first + c;
    const Chart& chart = charts[c].chart;
    const std::uint32_t page = page_of(packed, k);
    const double offset = page_offset(options, page);
    for (const auto& triangle : chart.triangles)
      for (const VertexIndex local : triangle) {
        Eigen::Vector2d& first = vertex_uv[chart.to_mesh_vertex[local]];
        if (!std::isnan(first.x())) continue;
        first = packed_uv(member, charts[c], packed, k, local, offset);
        vertex_page[chart.to_mesh_vertex[local]] = page;
      }
  }
}

//! The members' charts packed together, and where each member's charts start.
struct PackedMembers {
  PackResult result;
  std::vector<MemberRange> ranges;
  bool halved = false;  //!< the members' halved charts were packed where they have them
};

Result<PackedMembers> pack_members(std::span<const UnfoldedPrimitive> members, bool halved,
                                   const JobOptions& options, RunContext& run) {
  PackedMembers out;
  out.halved = halved;
  std::vector<PackChart> charts;
  for (const UnfoldedPrimitive& member : members) {
    const std::vector<FlatChart>& flats = halved && member.halved ? *member.halved : member.charts;
    out.ranges.push_back({charts.size(), flats.size()});
    for (const FlatChart& flat : flats) {
      PackChart c;
      c.points.reserve(flat.uv.uv.size());
      for (const Eigen::Vector2d& p : flat.uv.uv) c.points.push_back(member.world_scale * p);
      c.triangles = flat.chart.triangles;
      charts.push_back(std::move(c));
    }
  }
  if (!charts.empty()) {
    auto placed = pack(charts, options.pack, run);
    if (!placed) return std::unexpected(placed.error());
    out.result = std::move(*placed);
  }
  return out;
}

// Degenerate faces get all three corners at one UV point of a neighbouring chart: zero UV area, so they
// cannot flip, overlap or widen the gutter, and the file still has a UV on every corner.
void collapse_degenerate_faces(const Topology& topology, const PackOptions& pack, PrimitiveAtlas& out,
                               const std::vector<Eigen::Vector2d>& vertex_uv,
                               const std::vector<std::uint32_t>& vertex_page) {
  const double border = (pack.padding + 0.5) / pack.resolution;
  for (FaceIndex f = 0; f < topology.faces.size(); ++f) {
    if (!topology.degenerate[f]) continue;
    Eigen::Vector2d point(border, border);
    std::uint32_t page = 0;
    for (int k = 0; k < 3; ++k)
      if (!std::isnan(vertex_uv[topology.faces[f][k]].x())) {
        point = vertex_uv[topology.faces[f][k]];
        page = vertex_page[topology.faces[f][k]];
        break;
      }
    for (int k = 0; k < 3; ++k) out.uv.corner_uv[3 * f + k] = point;
    out.page[f] = page;
  }
}

}  // namespace

Result<std::vector<PrimitiveAtlas>> pack_primitives(std::span<const UnfoldedPrimitive> members,
                                                    const JobOptions& options, RunContext& run,
                                                    StageTimes& times) {
  const auto start = std::chrono::steady_clock::now();
  run.progress("pack", 0.0);
  const bool halved =
      std::any_of(members.begin(), members.end(), [](const auto& m) { return m.halved.has_value(); });
  // With halves, both layouts are packed at once, one per thread: each pack keeps two threads busy poorly
  // (spur gear: 1.12x faster on two than on one), and neither depends on the other.
  Result<PackedMembers> packed = fail(Errc::internal, "pack: not run"), tighter = packed;
  if (!halved) {
    packed = pack_members(members, false, options, run);
  } else {
    const RunContext quiet = run.without_progress();
    run.executor().parallel_for(2, [&](std::size_t k) {
      RunContext own = k == 0 ? run : quiet;
      try {
        (k == 0 ? packed : tighter) = pack_members(members, k == 1, options, own);
      } catch (const std::exception& e) {
        (k == 0 ? packed : tighter) = fail(Errc::internal, std::string("pack: ") + e.what());
      }
    });
  }
  if (!packed) return std::unexpected(packed.error());
  if (halved) {
    // Only a stop ends the job here: a layout of halves that fails to pack just loses to the one we have.
    if (!tighter && (tighter.error().code == Errc::cancelled || tighter.error().code == Errc::timeout))
      return std::unexpected(tighter.error());
    if (tighter && tighter->result.efficiency > packed->result.efficiency) packed = std::move(tighter);
  }
  std::vector<PrimitiveAtlas> out(members.size());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t m = 0; m < members.size(); ++m) {
    const UnfoldedPrimitive& member = members[m];
    PrimitiveAtlas& atlas = out[m];
    const std::vector<FlatChart>& charts = packed->halved && member.halved ? *member.halved : member.charts;
    atlas.repairs = member.repairs;
    atlas.gate = member.gate;
    if (&charts != &member.charts)
      atlas.gate.halved = member.halved_charts, atlas.gate.charts_final = charts.size();
    atlas.pages = packed->result.pages;
    atlas.uv.corner_uv.assign(3 * member.mesh->triangles.size(), Eigen::Vector2d(nan, nan));
    atlas.page.assign(member.mesh->triangles.size(), 0);
    assign_corner_uvs(member, charts, packed->result, packed->ranges[m], options.pack, atlas, run);
    const std::vector<std::uint8_t>& degenerate = member.topology.degenerate;
    if (std::any_of(degenerate.begin(), degenerate.end(), [](std::uint8_t d) { return d != 0; })) {
      std::vector<Eigen::Vector2d> vertex_uv;
      std::vector<std::uint32_t> vertex_page;
      first_vertex_uvs(member, charts, packed->result, packed->ranges[m], options.pack, vertex_uv,
                       vertex_page);
      collapse_degenerate_faces(member.topology, options.pack, atlas, vertex_uv, vertex_page);
    }
    // The file stores float32: round here so that the metrics measure exactly the UVs that are written.
    for (Eigen::Vector2d& uv : atlas.uv.corner_uv) uv = uv.cast<float>().cast<double>();
    for (std::size_t c = 0; c < packed->ranges[m].count; ++c)
      atlas.charts_scaled_down += packed->result.placements[packed->ranges[m].first + c].shrink < 1.0;
  }
  times.pack += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace unfold
