// unfold-components-bench: the atlas of N separate quads for growing N, to show that time grows linearly
// with the number of pieces (issue: 100k components in linear time), metrics included. Not part of ctest.
//   unfold-components-bench [N...]     default 10000 30000 100000 300000
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "metrics/metrics.h"
#include "pipeline/atlas_builder.h"
#include "support/fixtures.h"

int main(int argc, char** argv) {
  std::vector<std::size_t> sizes;
  for (int i = 1; i < argc; ++i) sizes.push_back(std::strtoull(argv[i], nullptr, 10));
  if (sizes.empty()) sizes = {10'000, 30'000, 100'000, 300'000};
  double first_per_piece = 0;
  for (std::size_t n : sizes) {
    const unfold::TriangleMesh mesh = unfold::fixtures::separate_quads(n);
    unfold::JobOptions options;
    options.pack.resolution = 8192;
    options.pack.padding = 1;
    unfold::RunContext run;
    unfold::StageTimes times;
    const auto start = std::chrono::steady_clock::now();
    auto atlas = unfold::build_atlas(mesh, options, run, times);
    if (!atlas) return std::fprintf(stderr, "FAIL %zu: %s\n", n, atlas.error().message.c_str()), 1;
    const auto measured_at = std::chrono::steady_clock::now();
    unfold::MetricsOptions metrics_options;
    metrics_options.resolution = options.pack.resolution;
    auto metrics = unfold::measure_atlas({mesh.positions, mesh.triangles, atlas->uv.corner_uv}, metrics_options, run);
    if (!metrics) return std::fprintf(stderr, "FAIL %zu: %s\n", n, metrics.error().message.c_str()), 1;
    const auto end = std::chrono::steady_clock::now();
    const double metrics_seconds = std::chrono::duration<double>(end - measured_at).count();
    const double seconds = std::chrono::duration<double>(end - start).count();
    const double per_piece = seconds / double(n);
    if (first_per_piece == 0) first_per_piece = per_piece;
    std::printf("%8zu pieces %8llu charts %llu overlapping pairs | segment %6.3f unfold %6.3f pack %6.3f "
                "metrics %6.3f total %6.3f s | %.2f us/piece (x%.2f of the first size)\n",
                n, static_cast<unsigned long long>(atlas->gate.charts_final),
                static_cast<unsigned long long>(metrics->overlapping_pairs), times.segment, times.unfold, times.pack,
                metrics_seconds, seconds, 1e6 * per_piece, per_piece / first_per_piece);
    std::fflush(stdout);
  }
  return 0;
}
