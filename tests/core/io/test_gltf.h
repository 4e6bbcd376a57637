#pragma once
//! Helpers for the io tests: hand-built GLB files, corpus resolvers, and per-corner attribute access.

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "io/document.h"
#include "io/scene.h"

namespace unfold::test {

//! A little-endian binary blob that glTF accessors point into.
struct Blob {
  std::vector<std::uint8_t> bytes;
  template <class T>
  std::size_t add(const std::vector<T>& values) {
    while (bytes.size() % 4) bytes.push_back(0);
    const std::size_t offset = bytes.size();
    bytes.resize(offset + values.size() * sizeof(T));
    std::memcpy(bytes.data() + offset, values.data(), values.size() * sizeof(T));
    return offset;
  }
};

//! A GLB file from a JSON document and its BIN chunk (buffers[0].byteLength is set to the blob size
//! unless `gltf` already has buffers).
std::vector<std::uint8_t> make_glb(nlohmann::json gltf, const Blob& blob);

//! A one-primitive glTF: float VEC3 positions and optional indices of `index_type` (0 = unindexed).
nlohmann::json one_primitive(std::size_t vertex_count, int mode, int index_type, std::size_t index_count,
                             Blob& blob, const std::vector<float>& positions,
                             const std::vector<std::uint32_t>& indices);

//! A KHR_mesh_quantization file: normalized i16 POSITION (stride 8), u8 VEC3 COLOR_0 (stride 4), u16
//! normalized TEXCOORD_0, one morph target given by a sparse accessor; primitive 0 is a u8-indexed strip,
//! primitive 1 an unindexed fan over the same 5 vertices. Valid for the Khronos validator.
std::vector<std::uint8_t> quantized_strip_fan_glb();

//! Reads a file from disk relative to a directory (what a CLI reading a .gltf would pass).
ResourceResolver directory_resolver(const std::filesystem::path& directory);

//! The raw bytes of element `vertex` of an attribute.
std::vector<std::uint8_t> element_bytes(const AttributeData& data, std::uint32_t vertex);

//! The attribute called `name` of a primitive's document data, or nullptr.
const AttributeData* find_attribute(const std::vector<NamedAttribute>& attributes, const std::string& name);

//! The corpus files (relative paths) of a folder, .glb/.gltf/.drc, recursively, sorted; synthetic/large
//! skipped.
std::vector<std::string> corpus_files(const std::string& folder);

//! manifest.json's `triangles` for a corpus file, or -1.
long long manifest_triangles(const std::string& relative_path);

}  // namespace unfold::test
