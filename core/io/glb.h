#pragma once
//! The GLB container (glTF 2.0 binary): a 12-byte header, a JSON chunk and an optional BIN chunk.

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "common/result.h"

namespace unfold {

struct GlbChunks {
  std::string_view json;                             //!< the JSON chunk's text (padding included)
  std::optional<std::span<const std::uint8_t>> bin;  //!< the first BIN chunk, when present
};

//! Splits a GLB file into its chunks; every declared length is checked against the real size.
Result<GlbChunks> parse_glb(std::span<const std::uint8_t> bytes);

//! Builds a GLB file: JSON padded with spaces, BIN (omitted when empty) padded with zeros.
std::vector<std::uint8_t> build_glb(std::string_view json, std::span<const std::uint8_t> bin);

}  // namespace unfold
