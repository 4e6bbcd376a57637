#pragma once
//! Raw Draco (.drc) input: the decoded mesh becomes one primitive of a synthesized glTF document, so the
//! writer treats it like any other glTF primitive.

#include <cstdint>
#include <span>

#include "io/scene.h"

namespace unfold {

//! Reads a raw Draco triangle mesh (point clouds are unprocessable).
Result<Scene> read_drc(std::span<const std::uint8_t> bytes, const ReadOptions& options);

}  // namespace unfold
