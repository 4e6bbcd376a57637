#include "client/files.h"

#include <fstream>
#include <string>

namespace unfold::cli {
namespace {

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

std::string percent_decode(std::string_view uri) {
  std::string out;
  for (std::size_t i = 0; i < uri.size(); ++i) {
    if (uri[i] == '%' && i + 2 < uri.size() && hex_value(uri[i + 1]) >= 0 && hex_value(uri[i + 2]) >= 0) {
      out.push_back(static_cast<char>(hex_value(uri[i + 1]) * 16 + hex_value(uri[i + 2])));
      i += 2;
    } else {
      out.push_back(uri[i]);
    }
  }
  return out;
}

}  // namespace

Result<std::vector<std::uint8_t>> read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return fail(Errc::invalid_argument, "cannot read '" + path.string() + "'");
  // Blocks, not istreambuf_iterator's character at a time (1 ms on a 170 KiB model); a pipe has no size to
  // ask for, so the buffer grows as it fills.
  constexpr std::size_t kBlock = std::size_t{1} << 16;
  std::vector<std::uint8_t> bytes;
  for (;;) {
    const std::size_t filled = bytes.size();
    bytes.resize(filled + kBlock);
    in.read(reinterpret_cast<char*>(bytes.data() + filled), static_cast<std::streamsize>(kBlock));
    bytes.resize(filled + static_cast<std::size_t>(in.gcount()));
    if (!in) break;
  }
  if (in.bad()) return fail(Errc::invalid_argument, "error while reading '" + path.string() + "'");
  return bytes;
}

Status write_file(const std::filesystem::path& path, std::span<const std::uint8_t> bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (out) out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  if (!out) return fail(Errc::invalid_argument, "cannot write '" + path.string() + "'");
  return {};
}

ResourceResolver resolver_next_to(const std::filesystem::path& gltf_path) {
  const std::filesystem::path base = gltf_path.parent_path();
  return [base](std::string_view uri) -> Result<std::vector<std::uint8_t>> {
    const std::filesystem::path relative = percent_decode(uri);
    if (relative.is_absolute() || uri.find("://") != std::string_view::npos)
      return fail(Errc::unsupported, "external URI '" + std::string(uri) + "' is not a relative file path");
    return read_file(base / relative);
  };
}

}  // namespace unfold::cli
