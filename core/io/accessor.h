#pragma once
//! Reading glTF accessors from the JSON and the loaded buffers, with every offset, stride and count checked
//! against the real buffer sizes before anything is allocated.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "common/result.h"
#include "io/document.h"

namespace unfold {

//! A non-negative integer member of a JSON object: nullopt when absent; an error (at `pointer`) when present
//! but not a non-negative integer.
Result<std::optional<std::uint64_t>> json_index(const nlohmann::json& object, const char* key,
                                                const std::string& pointer);

//! The bytes of bufferView `index`, checked against its buffer.
Result<std::span<const std::uint8_t>> buffer_view_bytes(const nlohmann::json& gltf,
                                                        const std::vector<std::vector<std::uint8_t>>& buffers,
                                                        std::uint64_t index);

//! The accessor `index`, densified. `max_count` bounds the declared count (too_large above it).
Result<AttributeData> read_accessor(const nlohmann::json& gltf,
                                    const std::vector<std::vector<std::uint8_t>>& buffers,
                                    std::uint64_t index, std::uint64_t max_count);

//! An index accessor (SCALAR, unsigned 8/16/32-bit) as 32-bit values.
Result<std::vector<std::uint32_t>> read_indices(const nlohmann::json& gltf,
                                                const std::vector<std::vector<std::uint8_t>>& buffers,
                                                std::uint64_t index, std::uint64_t max_count);

}  // namespace unfold
