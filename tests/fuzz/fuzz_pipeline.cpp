//! libFuzzer target: the whole pipeline (import, segment, unfold, pack, export, metrics) on tiny meshes.
//! Inputs over 16 KB or declaring more than 2000 triangles are skipped so each run stays short; a deadline
//! turns any slow case into a timeout error instead of a fuzzer hang (libFuzzer's -timeout catches stages
//! that stop polling run.check()).

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <span>

#include "pipeline/pipeline.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 16 * 1024) return -1;
  const std::span<const std::uint8_t> bytes(data, size);
  unfold::ReadOptions read;
  read.max_vertices = 6000;
  auto scene = unfold::read_scene(bytes, read);
  if (!scene) return -1;
  std::size_t triangles = 0;
  for (const auto& p : scene->primitives) triangles += p.mesh_data.triangles.size();
  if (triangles > 2000) return -1;

  unfold::JobRequest request;
  request.input = bytes;
  request.options.pack.resolution = 128;  // a small atlas: packing time grows with the resolution
  unfold::RunContext run(nullptr, nullptr, std::chrono::steady_clock::now() + std::chrono::seconds(3));
  auto result = unfold::run_job(request, run);
  if (result && result->output.empty()) __builtin_trap();  // success must produce a file
  return 0;
}
