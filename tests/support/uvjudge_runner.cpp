#include "support/uvjudge_runner.h"

#include <cstdio>

#include "support/corpus.h"

namespace unfold::corpus {

std::optional<nlohmann::json> run_uvjudge(const std::filesystem::path& file, int uv_set, int resolution,
                                          const std::optional<std::filesystem::path>& original) {
  auto judge = uvjudge();
  if (!judge) return std::nullopt;
  std::string command = "node '" + judge->string() + "' '" + file.string() + "' --uv " + std::to_string(uv_set) +
                        " --resolution " + std::to_string(resolution) + " --json -";
  if (original) command += " --original '" + original->string() + "'";
  command += " 2>/dev/null";
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return std::nullopt;
  std::string out;
  char buffer[65536];
  for (std::size_t n; (n = fread(buffer, 1, sizeof buffer, pipe)) > 0;) out.append(buffer, n);
  if (pclose(pipe) != 0) return std::nullopt;
  auto report = nlohmann::json::parse(out, nullptr, false);
  if (report.is_discarded()) return std::nullopt;
  return report;
}

}  // namespace unfold::corpus
