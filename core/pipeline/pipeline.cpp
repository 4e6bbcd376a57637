#include "pipeline/pipeline.h"

#include <algorithm>
#include <chrono>
#include <exception>
#include <mutex>
#include <span>
#include <string>
#include <vector>

#include "pipeline/atlas_builder.h"
#include "pipeline/report.h"

namespace unfold {
namespace {

using Clock = std::chrono::steady_clock;

//! Groups of fewer triangles are built at once when there are at least kTogetherGroups of them. A larger one
//! keeps every thread busy by itself (FlightHelmet's 20k-triangle primitives pack 1.7x faster on two threads
//! than on one), and a few groups at once leave threads idle (CesiumMilkTruck's four: 4% slower).
constexpr std::size_t kAloneTriangles = 8192;
constexpr std::size_t kTogetherGroups = 8;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

Result<Scene> import_scene(const JobRequest& request, RunContext& run, StageTimes& times) {
  const auto start = Clock::now();
  run.progress("import", 0.0);
  ReadOptions read;
  read.resolver = request.resolver;
  read.read_uv0 = request.options.seams.uv0;  // decoded only when asked: they cost memory per vertex
  read.read_normals = request.options.seams.normals;
  auto scene = read_scene(request.input, read);
  times.import += seconds_since(start);
  if (!scene) return scene;
  if (scene->primitives.empty())
    return fail(Errc::unprocessable, "the file has no triangle primitives to unwrap");
  return scene;
}

UvLayoutView layout_of(const ScenePrimitive& primitive, const PrimitiveAtlas& atlas,
                       const JobOptions& options) {
  return UvLayoutView(primitive.mesh_data.positions, primitive.mesh_data.triangles, atlas.uv.corner_uv,
                      atlas.page, options.pack.pages == PageLayout::udim);
}

Result<AtlasMetrics> measure_layout(const UvLayoutView& layout, const JobOptions& options, RunContext& run) {
  MetricsOptions metrics;
  metrics.resolution = options.pack.resolution;
  return measure_atlas(layout, metrics, run);
}

//! The atlas group of each primitive (AtlasScope), numbered in order of first appearance.
std::vector<std::size_t> atlas_groups(const Scene& scene, AtlasScope scope) {
  std::vector<std::size_t> group(scene.primitives.size());
  std::vector<std::uint32_t> keys;
  for (std::size_t p = 0; p < scene.primitives.size(); ++p) {
    const std::uint32_t key = scope == AtlasScope::primitive ? static_cast<std::uint32_t>(p)
                              : scope == AtlasScope::mesh    ? scene.primitives[p].mesh
                                                             : 0u;
    const auto it = std::find(keys.begin(), keys.end(), key);
    group[p] = static_cast<std::size_t>(it - keys.begin());
    if (it == keys.end()) keys.push_back(key);
  }
  return group;
}

//! One shared atlas as a single layout, positions in world units, so that the metrics see every member's
//! charts together (the way `uvjudge --atlas mesh|file` does, with world-space density).
UvLayout group_layout(const Scene& scene, std::span<const PrimitiveAtlas> atlases, std::span<const std::size_t> members,
                      const JobOptions& options) {
  UvLayout out;
  out.udim = options.pack.pages == PageLayout::udim;
  for (std::size_t p : members) {
    const ScenePrimitive& prim = scene.primitives[p];
    const auto base = static_cast<std::uint32_t>(out.positions.size());
    for (const auto& x : prim.mesh_data.positions) out.positions.push_back(prim.world_scale * x);
    for (const auto& t : prim.mesh_data.triangles) out.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
    out.corner_uv.insert(out.corner_uv.end(), atlases[p].uv.corner_uv.begin(), atlases[p].uv.corner_uv.end());
    out.page.insert(out.page.end(), atlases[p].page.begin(), atlases[p].page.end());
  }
  return out;
}

//! Unfolds every primitive of atlas group g, then packs the group together. One atlas per primitive.
Status build_group(const Scene& scene, std::span<const std::size_t> group, std::size_t g,
                   const JobOptions& options, RunContext& run, StageTimes& times,
                   std::vector<PrimitiveAtlas>& atlases) {
  std::vector<UnfoldedPrimitive> members;
  std::vector<std::size_t> index;
  for (std::size_t p = 0; p < scene.primitives.size(); ++p) {
    if (group[p] != g) continue;
    UNFOLD_RETURN_IF_ERROR(run.check());
    auto unfolded =
        unfold_primitive(scene.primitives[p].mesh_data, options, run, times, scene.primitives[p].attributes);
    if (!unfolded) return std::unexpected(unfolded.error());
    // A primitive alone in its atlas keeps object units (its density is its own); shared atlases use
    // world units.
    unfolded->world_scale = options.atlas == AtlasScope::primitive && options.pack.texels_per_unit <= 0
                                ? 1.0
                                : scene.primitives[p].world_scale;
    members.push_back(std::move(*unfolded));
    index.push_back(p);
  }
  auto packed = pack_primitives(members, options, run, times);
  if (!packed) return std::unexpected(packed.error());
  for (std::size_t k = 0; k < index.size(); ++k) atlases[index[k]] = std::move((*packed)[k]);
  return {};
}

//! The atlas of every primitive, group by group. Many small groups are built at once, the largest first,
//! each on one thread: a small primitive's unfolding and packing keep two threads busy poorly (KenneyAlien's
//! 18 primitives: pack 1.13x faster on two threads than on one; built at once, the job is a fifth faster). The
//! others are built alone, in group order, their stages using every thread. Each group's atlas depends on
//! nothing else, so the result is the same; the first failing group, in group order, fails the job. The
//! concurrent groups' stage times are summed.
Result<std::vector<PrimitiveAtlas>> build_atlases(const Scene& scene, std::span<const std::size_t> group,
                                                  const JobOptions& options, RunContext& run, StageTimes& times) {
  std::vector<PrimitiveAtlas> atlases(scene.primitives.size());
  const std::size_t groups = group.empty() ? 0 : *std::max_element(group.begin(), group.end()) + 1;
  std::vector<std::size_t> triangles(groups, 0);
  for (std::size_t p = 0; p < scene.primitives.size(); ++p)
    triangles[group[p]] += scene.primitives[p].mesh_data.triangles.size();
  std::vector<std::size_t> together;  // the small groups, largest first
  for (std::size_t g = 0; g < groups; ++g)
    if (triangles[g] < kAloneTriangles) together.push_back(g);
  std::stable_sort(together.begin(), together.end(),
                   [&](auto a, auto b) { return triangles[a] > triangles[b]; });
  if (together.size() < kTogetherGroups || run.executor().concurrency() < 2) together.clear();
  std::vector<char> alone(groups, 1);
  for (std::size_t g : together) alone[g] = 0;
  // Every group is built even after one fails, so that the error reported does not depend on the order.
  std::vector<Status> status(groups);
  for (std::size_t g = 0; g < groups; ++g)
    if (alone[g]) status[g] = build_group(scene, group, g, options, run, times, atlases);
  std::vector<StageTimes> group_times(groups);
  const RunContext quiet = run.without_progress();  // the groups' stages would interleave: the caller reports
  std::mutex reporting;
  std::size_t built = 0;
  run.executor().parallel_for(together.size(), [&](std::size_t k) {
    const std::size_t g = together[k];
    RunContext own = quiet;
    try {
      status[g] = build_group(scene, group, g, options, own, group_times[g], atlases);
    } catch (const std::exception& e) {
      status[g] = fail(Errc::internal, std::string("atlas: ") + e.what());
    }
    std::lock_guard lock(reporting);  // in order, so that the fraction only grows
    run.progress("pack", static_cast<double>(++built) / static_cast<double>(together.size()));
  });
  for (const Status& s : status) UNFOLD_RETURN_IF_ERROR(s);
  for (const StageTimes& t : group_times)
    times.segment += t.segment, times.unfold += t.unfold, times.pack += t.pack;
  return atlases;
}

}  // namespace

Result<JobResult> run_job(const JobRequest& request, RunContext& run) {
  const auto start = Clock::now();
  StageTimes times;
  auto scene = import_scene(request, run, times);
  if (!scene) return std::unexpected(scene.error());

  const std::vector<std::size_t> group = atlas_groups(*scene, request.options.atlas);
  auto built = build_atlases(*scene, group, request.options, run, times);
  if (!built) return std::unexpected(built.error());
  std::vector<PrimitiveUv> uvs;
  std::vector<PrimitiveReport> reports(scene->primitives.size());
  for (std::size_t p = 0; p < scene->primitives.size(); ++p) {
    reports[p].primitive = &scene->primitives[p];
    reports[p].repairs = (*built)[p].repairs;
    reports[p].gate = (*built)[p].gate;
    reports[p].charts_scaled_down = (*built)[p].charts_scaled_down;
    uvs.push_back(std::move((*built)[p].uv));  // lent to the writer, not copied: 66 MB on 1.4M triangles
  }

  const auto export_start = Clock::now();
  run.progress("export", 0.0);
  auto written = write_scene(*scene, uvs, request.options.output);
  for (std::size_t p = 0; p < uvs.size(); ++p) (*built)[p].uv = std::move(uvs[p]);
  // The metrics read only the primitives' meshes: the parsed input goes, and its memory serves them.
  scene->document.reset();
  times.exporting += seconds_since(export_start);
  if (!written) return std::unexpected(written.error());

  const auto metrics_start = Clock::now();
  for (std::size_t p = 0; p < scene->primitives.size(); ++p) {
    run.progress("metrics", double(p) / double(scene->primitives.size()));
    auto measured = measure_layout(layout_of(scene->primitives[p], (*built)[p], request.options), request.options, run);
    if (!measured) return std::unexpected(measured.error());
    reports[p].metrics = std::move(*measured);
    reports[p].written = written->primitives[p];
  }
  std::vector<AtlasReport> shared;
  if (request.options.atlas != AtlasScope::primitive) {
    const std::size_t groups = *std::max_element(group.begin(), group.end()) + 1;
    for (std::size_t g = 0; g < groups; ++g) {
      AtlasReport entry;
      for (std::size_t p = 0; p < group.size(); ++p)
        if (group[p] == g) entry.primitives.push_back(p);
      auto measured = measure_layout(group_layout(*scene, *built, entry.primitives, request.options), request.options, run);
      if (!measured) return std::unexpected(measured.error());
      entry.metrics = std::move(*measured);
      shared.push_back(std::move(entry));
    }
  }
  times.metrics += seconds_since(metrics_start);

  JobResult result;
  result.output = std::move(written->bytes);
  result.metrics = make_report(reports, shared, request.options, times, seconds_since(start));
  run.progress("metrics", 1.0);
  return result;
}

}  // namespace unfold
