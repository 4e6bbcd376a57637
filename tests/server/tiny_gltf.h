#pragma once
//! A small real model for server tests: an n x n grid of quads as glTF JSON with its buffer embedded as a
//! base64 data URI, so that the real pipeline can unwrap it in milliseconds. `tag` goes into the asset's
//! generator string, so bodies with different tags differ (and make different jobs) while the geometry
//! stays the same.

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace unfold::server::test {

inline std::string base64(const std::vector<std::uint8_t>& bytes) {
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const std::uint32_t b0 = bytes[i];
    const std::uint32_t b1 = i + 1 < bytes.size() ? bytes[i + 1] : 0;
    const std::uint32_t b2 = i + 2 < bytes.size() ? bytes[i + 2] : 0;
    const std::uint32_t triple = (b0 << 16) | (b1 << 8) | b2;
    out += kAlphabet[(triple >> 18) & 63];
    out += kAlphabet[(triple >> 12) & 63];
    out += i + 1 < bytes.size() ? kAlphabet[(triple >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? kAlphabet[triple & 63] : '=';
  }
  return out;
}

//! 2 n^2 triangles over (n + 1)^2 vertices in the unit square (z = 0), 16-bit indices.
inline std::string tiny_gltf(int n, long long tag = 0) {
  std::vector<std::uint8_t> buffer;
  const auto put = [&buffer](const void* data, std::size_t size) {
    const auto* bytes = static_cast<const std::uint8_t*>(data);
    buffer.insert(buffer.end(), bytes, bytes + size);
  };
  for (int y = 0; y <= n; ++y)
    for (int x = 0; x <= n; ++x) {
      const float p[3] = {static_cast<float>(x) / n, static_cast<float>(y) / n, 0.0f};
      put(p, sizeof p);
    }
  const std::size_t index_offset = buffer.size();
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const auto v = [n](int i, int j) { return static_cast<std::uint16_t>(j * (n + 1) + i); };
      const std::uint16_t quad[6] = {v(x, y), v(x + 1, y),     v(x + 1, y + 1),
                                     v(x, y), v(x + 1, y + 1), v(x, y + 1)};
      put(quad, sizeof quad);
    }
  const std::size_t vertices = static_cast<std::size_t>((n + 1) * (n + 1));
  const std::size_t indices = static_cast<std::size_t>(6 * n * n);
  const std::string s = std::to_string(buffer.size());
  return R"({"asset":{"version":"2.0","generator":"unfold-test-)" + std::to_string(tag) +
         R"("},"scene":0,"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}],)"
         R"("meshes":[{"primitives":[{"attributes":{"POSITION":0},"indices":1,"mode":4}]}],)"
         R"("accessors":[{"bufferView":0,"componentType":5126,"count":)" +
         std::to_string(vertices) +
         R"(,"type":"VEC3","min":[0,0,0],"max":[1,1,0]},)"
         R"({"bufferView":1,"componentType":5123,"count":)" +
         std::to_string(indices) +
         R"(,"type":"SCALAR"}],)"
         R"("bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":)" +
         std::to_string(index_offset) + R"(},{"buffer":0,"byteOffset":)" + std::to_string(index_offset) +
         R"(,"byteLength":)" + std::to_string(buffer.size() - index_offset) +
         R"(}],)"
         R"("buffers":[{"byteLength":)" +
         s + R"(,"uri":"data:application/octet-stream;base64,)" + base64(buffer) + R"("}]})";
}

}  // namespace unfold::server::test
