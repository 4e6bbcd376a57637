#pragma once
//! The triangle count a glTF/GLB body declares, read from its JSON alone (accessor counts), so that
//! --max-triangles is enforced at POST before any decoding. Draco bodies declare nothing cheaply readable:
//! the worker counts those after decoding (see routes.cpp).

#include <cstdint>
#include <optional>
#include <string_view>

namespace unfold::server {

//! Sum over every triangle primitive (modes 4, 5, 6) of every mesh of the triangles its indices (or, without
//! indices, its POSITION accessor) count implies; nullopt for a raw Draco body or JSON we cannot read (the
//! pipeline then reports the problem itself).
std::optional<std::uint64_t> declared_triangles(std::string_view body);

}  // namespace unfold::server
