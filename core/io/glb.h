#pragma once
//! The GLB container (glTF 2.0 binary): a 12-byte header, a JSON chunk and an optional BIN chunk.

#include <cstdint>
#include <functional>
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
//! The same with a BIN chunk of `bin_size` bytes that `append_bin` appends to the file being built (at most
//! that many; the rest is zeros): a buffer kept in pieces is copied once, into the file.
std::vector<std::uint8_t> build_glb(std::string_view json, std::size_t bin_size,
                                    const std::function<void(std::vector<std::uint8_t>&)>& append_bin);

}  // namespace unfold
