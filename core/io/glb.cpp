#include "io/glb.h"

#include <cstring>

namespace unfold {

namespace {

constexpr std::uint32_t kMagic = 0x46546C67;      // "glTF"
constexpr std::uint32_t kJsonChunk = 0x4E4F534A;  // "JSON"
constexpr std::uint32_t kBinChunk = 0x004E4942;   // "BIN\0"

std::uint32_t read_u32(std::span<const std::uint8_t> bytes, std::size_t at) {
  std::uint32_t v = 0;
  std::memcpy(&v, bytes.data() + at, 4);  // GLB is little-endian, as are our hosts
  return v;
}

void append_u32(std::vector<std::uint8_t>& out, std::uint32_t v) {
  for (int shift = 0; shift < 32; shift += 8) out.push_back(static_cast<std::uint8_t>(v >> shift));
}

}  // namespace

Result<GlbChunks> parse_glb(std::span<const std::uint8_t> bytes) {
  if (bytes.size() < 12 || read_u32(bytes, 0) != kMagic)
    return fail(Errc::malformed_input, "GLB header is truncated");
  if (read_u32(bytes, 4) != 2) return fail(Errc::unsupported, "only GLB version 2 is supported");
  const std::uint32_t length = read_u32(bytes, 8);
  if (length > bytes.size())
    return fail(Errc::malformed_input, "GLB header declares " + std::to_string(length) +
                                           " bytes but the file has " + std::to_string(bytes.size()));
  if (length < 20) return fail(Errc::malformed_input, "GLB has no JSON chunk");
  bytes = bytes.first(length);
  GlbChunks chunks;
  bool have_json = false;
  std::size_t at = 12;
  while (at < bytes.size()) {
    if (bytes.size() - at < 8) return fail(Errc::malformed_input, "GLB chunk header is truncated");
    const std::uint32_t chunk_length = read_u32(bytes, at);
    const std::uint32_t chunk_type = read_u32(bytes, at + 4);
    at += 8;
    if (chunk_length > bytes.size() - at)
      return fail(Errc::malformed_input,
                  "GLB chunk length " + std::to_string(chunk_length) + " exceeds the file");
    const auto data = bytes.subspan(at, chunk_length);
    if (!have_json) {
      if (chunk_type != kJsonChunk) return fail(Errc::malformed_input, "the first GLB chunk is not JSON");
      chunks.json = std::string_view(reinterpret_cast<const char*>(data.data()), data.size());
      have_json = true;
    } else if (chunk_type == kBinChunk && !chunks.bin) {
      chunks.bin = data;
    }
    at += chunk_length;
    at += (4 - at % 4) % 4;  // chunks are 4-byte aligned; tolerate a missing final pad
  }
  if (!have_json) return fail(Errc::malformed_input, "GLB has no JSON chunk");
  return chunks;
}

std::vector<std::uint8_t> build_glb(std::string_view json, std::span<const std::uint8_t> bin) {
  return build_glb(json, bin.size(),
                   [&](std::vector<std::uint8_t>& out) { out.insert(out.end(), bin.begin(), bin.end()); });
}

std::vector<std::uint8_t> build_glb(std::string_view json, std::size_t bin_size,
                                    const std::function<void(std::vector<std::uint8_t>&)>& append_bin) {
  const std::size_t json_padded = (json.size() + 3) / 4 * 4;
  const std::size_t bin_padded = (bin_size + 3) / 4 * 4;
  const std::size_t total = 12 + 8 + json_padded + (bin_size == 0 ? 0 : 8 + bin_padded);
  std::vector<std::uint8_t> out;
  out.reserve(total);
  append_u32(out, kMagic);
  append_u32(out, 2);
  append_u32(out, static_cast<std::uint32_t>(total));
  append_u32(out, static_cast<std::uint32_t>(json_padded));
  append_u32(out, kJsonChunk);
  out.insert(out.end(), json.begin(), json.end());
  out.resize(out.size() + (json_padded - json.size()), ' ');
  if (bin_size > 0) {
    append_u32(out, static_cast<std::uint32_t>(bin_padded));
    append_u32(out, kBinChunk);
    const std::size_t bin_start = out.size();
    append_bin(out);
    out.resize(bin_start + bin_padded, 0);
  }
  return out;
}

}  // namespace unfold
