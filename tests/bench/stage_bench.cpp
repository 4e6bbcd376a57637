// unfold-bench: times each pipeline stage on meshes and prints triangles per second. Not part of ctest.
//   unfold-bench FILE...        (scripts/bench.sh passes a default set of corpus meshes)
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "client/files.h"
#include "pipeline/pipeline.h"

namespace {

int bench_file(const std::filesystem::path& path) {
  auto bytes = unfold::cli::read_file(path);
  if (!bytes) return std::fprintf(stderr, "skip %s: %s\n", path.c_str(), bytes.error().message.c_str()), 0;
  unfold::RunContext run;
  auto result = unfold::run_job({*bytes, {}, unfold::cli::resolver_next_to(path)}, run);
  if (!result) return std::fprintf(stderr, "FAIL %s: %s\n", path.c_str(), result.error().message.c_str()), 1;
  const auto& s = result->metrics["summary"];
  const auto& t = s["timings"];
  const double tris = s["triangles"].get<double>();
  auto rate = [&](const char* stage) { return t[stage].get<double>() > 0 ? tris / t[stage].get<double>() : 0.0; };
  std::printf("%-40s %9.0f tris %6llu charts | import %6.3f segment %6.3f unfold %6.3f pack %6.3f export %6.3f "
              "metrics %6.3f total %6.3f s | %.2e tri/s segment, %.2e tri/s unfold, %.2e tri/s job\n",
              path.filename().c_str(), tris, s["charts"].get<unsigned long long>(), t["import"].get<double>(),
              t["segment"].get<double>(), t["unfold"].get<double>(), t["pack"].get<double>(),
              t["export"].get<double>(), t["metrics"].get<double>(), t["total"].get<double>(), rate("segment"),
              rate("unfold"), rate("total"));
  std::fflush(stdout);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::filesystem::path> files;
  for (int i = 1; i < argc; ++i) files.emplace_back(argv[i]);
  if (files.empty()) return std::fprintf(stderr, "usage: unfold-bench FILE... (or scripts/bench.sh)\n"), 2;
  int failures = 0;
  for (const auto& file : files) failures += bench_file(file);
  return failures == 0 ? 0 : 1;
}
