#pragma once
//! Whole-file reads and writes with errors as values, and the resolver for a .gltf's external files.

#include <cstdint>
#include <filesystem>
#include <span>
#include <vector>

#include "common/result.h"
#include "io/scene.h"

namespace unfold::cli {

Result<std::vector<std::uint8_t>> read_file(const std::filesystem::path& path);
Status write_file(const std::filesystem::path& path, std::span<const std::uint8_t> bytes);

//! Resolves a glTF URI (percent-encoded, relative) against the directory of the file that names it.
ResourceResolver resolver_next_to(const std::filesystem::path& gltf_path);

}  // namespace unfold::cli
