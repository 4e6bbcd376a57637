#include "pipeline/pipeline.h"

#include <chrono>

#include "pipeline/atlas_builder.h"
#include "pipeline/report.h"

namespace unfold {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

Result<Scene> import_scene(const JobRequest& request, RunContext& run, StageTimes& times) {
  const auto start = Clock::now();
  run.progress("import", 0.0);
  ReadOptions read;
  read.resolver = request.resolver;
  auto scene = read_scene(request.input, read);
  times.import += seconds_since(start);
  if (!scene) return scene;
  if (scene->primitives.empty())
    return fail(Errc::unprocessable, "the file has no triangle primitives to unwrap");
  return scene;
}

Result<AtlasMetrics> measure_primitive(const ScenePrimitive& primitive, const PrimitiveUv& uv,
                                       const JobOptions& options, RunContext& run) {
  UvLayout layout{primitive.mesh_data.positions, primitive.mesh_data.triangles, uv.corner_uv};
  MetricsOptions metrics;
  metrics.resolution = options.pack.resolution;
  return measure_atlas(layout, metrics, run);
}

}  // namespace

Result<JobResult> run_job(const JobRequest& request, RunContext& run) {
  const auto start = Clock::now();
  StageTimes times;
  auto scene = import_scene(request, run, times);
  if (!scene) return std::unexpected(scene.error());

  std::vector<PrimitiveUv> uvs;
  std::vector<PrimitiveReport> reports(scene->primitives.size());
  for (std::size_t p = 0; p < scene->primitives.size(); ++p) {
    UNFOLD_RETURN_IF_ERROR(run.check());
    auto atlas = build_atlas(scene->primitives[p].mesh_data, request.options, run, times);
    if (!atlas) return std::unexpected(atlas.error());
    reports[p].primitive = &scene->primitives[p];
    reports[p].repairs = atlas->repairs;
    reports[p].gate = atlas->gate;
    uvs.push_back(std::move(atlas->uv));
  }

  const auto export_start = Clock::now();
  run.progress("export", 0.0);
  auto written = write_scene(*scene, uvs, request.options.output);
  times.exporting += seconds_since(export_start);
  if (!written) return std::unexpected(written.error());

  const auto metrics_start = Clock::now();
  for (std::size_t p = 0; p < scene->primitives.size(); ++p) {
    run.progress("metrics", double(p) / double(scene->primitives.size()));
    auto measured = measure_primitive(scene->primitives[p], uvs[p], request.options, run);
    if (!measured) return std::unexpected(measured.error());
    reports[p].metrics = std::move(*measured);
    reports[p].written = written->primitives[p];
  }
  times.metrics += seconds_since(metrics_start);

  JobResult result;
  result.output = std::move(written->bytes);
  result.metrics = make_report(reports, request.options, times, seconds_since(start));
  run.progress("metrics", 1.0);
  return result;
}

}  // namespace unfold
