// unfold-bench: times each pipeline stage on meshes and prints triangles per second. Not part of ctest.
//   unfold-bench [--threads N[,N...]] FILE...   (scripts/bench.sh passes the corpus meshes)
// Each file runs once per thread count (default: the hardware concurrency); the charts of a job are unfolded
// on a pool of that many threads, as `unfold local --threads N` does.
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <filesystem>
#include <string>
#include <vector>

#include "client/files.h"
#include "common/heap_tuning.h"
#include "pipeline/pipeline.h"
#include "pool/thread_pool.h"

namespace {

int bench_file(const std::filesystem::path& path, std::size_t threads) {
  auto bytes = unfold::cli::read_file(path);
  if (!bytes) return std::fprintf(stderr, "skip %s: %s\n", path.c_str(), bytes.error().message.c_str()), 0;
  unfold::ThreadPool pool(threads);
  unfold::RunContext run;
  run.set_executor(&pool);
  auto result = unfold::run_job({*bytes, {}, unfold::cli::resolver_next_to(path)}, run);
  if (!result) return std::fprintf(stderr, "FAIL %s: %s\n", path.c_str(), result.error().message.c_str()), 1;
  const auto& s = result->metrics["summary"];
  const auto& t = s["timings"];
  const double tris = s["triangles"].get<double>();
  auto rate = [&](const char* stage) { return t[stage].get<double>() > 0 ? tris / t[stage].get<double>() : 0.0; };
  std::printf("%-40s %2zu thr %9.0f tris %6llu charts | import %6.3f segment %6.3f unfold %6.3f pack %6.3f export %6.3f "
              "metrics %6.3f total %6.3f s | %.2e tri/s segment, %.2e tri/s unfold, %.2e tri/s job\n",
              path.filename().c_str(), threads, tris, s["charts"].get<unsigned long long>(), t["import"].get<double>(),
              t["segment"].get<double>(), t["unfold"].get<double>(), t["pack"].get<double>(),
              t["export"].get<double>(), t["metrics"].get<double>(), t["total"].get<double>(), rate("segment"),
              rate("unfold"), rate("total"));
  std::fflush(stdout);
  return 0;
}

// "1,2" -> {1, 2}; nothing for a malformed list.
std::vector<std::size_t> parse_threads(const std::string& text) {
  std::vector<std::size_t> counts;
  std::stringstream list(text);
  for (std::string item; std::getline(list, item, ',');) {
    const long n = std::strtol(item.c_str(), nullptr, 10);
    if (n < 1 || n > 256) return {};
    counts.push_back(static_cast<std::size_t>(n));
  }
  return counts;
}

}  // namespace

int main(int argc, char** argv) {
  unfold::keep_freed_memory_for_reuse(std::size_t{2} << 30);  // as the CLI runs its jobs
  unfold::reserve_heap_on_huge_pages(std::size_t{1} << 30);
  std::vector<std::filesystem::path> files;
  std::vector<std::size_t> threads{unfold::default_thread_count()};
  for (int i = 1; i < argc; ++i) {
    if (std::string(argv[i]) == "--threads" && i + 1 < argc)
      threads = parse_threads(argv[++i]);
    else
      files.emplace_back(argv[i]);
  }
  if (files.empty() || threads.empty())
    return std::fprintf(stderr, "usage: unfold-bench [--threads N[,N...]] FILE... (or scripts/bench.sh)\n"), 2;
  int failures = 0;
  for (const auto& file : files)
    for (std::size_t n : threads) failures += bench_file(file, n);
  return failures == 0 ? 0 : 1;
}
