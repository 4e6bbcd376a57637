#pragma once
//! Runs the independent judge (../shared/tools/uvjudge) on a file and returns its JSON report.

#include <filesystem>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

namespace unfold::corpus {

//! `node uvjudge.mjs FILE --uv N --resolution R [--original ORIG] --json -`; nullopt when it could not run.
std::optional<nlohmann::json> run_uvjudge(const std::filesystem::path& file, int uv_set, int resolution,
                                          const std::optional<std::filesystem::path>& original);

}  // namespace unfold::corpus
