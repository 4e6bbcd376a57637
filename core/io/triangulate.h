#pragma once
//! glTF primitive modes 4/5/6 to a triangle list, exactly as uvjudge's README "Triangulation" defines it.

#include <cstdint>
#include <span>
#include <vector>

#include "common/result.h"
#include "mesh/mesh.h"

namespace unfold {

//! Mode 4: every 3 corners (a trailing partial triangle is ignored), degenerate ones kept. Mode 5 (strip):
//! triangle i = (v_i, v_{i+1+i%2}, v_{i+2-i%2}); mode 6 (fan): (v_{i+1}, v_{i+2}, v_0); strip/fan triangles
//! with a repeated index are dropped. An index >= vertex_count is malformed_input.
Result<std::vector<Triangle>> triangulate(std::span<const std::uint32_t> corners, int mode,
                                          std::uint32_t vertex_count);

}  // namespace unfold
