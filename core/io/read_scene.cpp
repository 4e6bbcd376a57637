//! read_scene: sniffs the container (GLB magic, JSON, Draco magic) and dispatches.

#include <algorithm>
#include <exception>
#include <new>
#include <string>

#include "io/read_drc.h"
#include "io/read_gltf.h"

namespace unfold {

namespace {

bool starts_with(std::span<const std::uint8_t> bytes, std::string_view magic) {
  return bytes.size() >= magic.size() &&
         std::equal(magic.begin(), magic.end(), bytes.begin(),
                    [](char a, std::uint8_t b) { return static_cast<std::uint8_t>(a) == b; });
}

//! The first non-whitespace byte (a UTF-8 BOM skipped), or 0.
std::uint8_t first_text_byte(std::span<const std::uint8_t> bytes) {
  std::size_t i = starts_with(bytes, "\xEF\xBB\xBF") ? 3 : 0;
  while (i < bytes.size() && (bytes[i] == ' ' || bytes[i] == '\t' || bytes[i] == '\n' || bytes[i] == '\r'))
    ++i;
  return i < bytes.size() ? bytes[i] : 0;
}

Result<Scene> check_triangles(Result<Scene> scene) {
  if (!scene) return scene;
  std::size_t triangles = 0;
  for (const auto& p : scene->primitives) triangles += p.mesh_data.triangles.size();
  if (triangles == 0) return fail(Errc::unprocessable, "the file has no triangles");
  return scene;
}

}  // namespace

Result<Scene> read_scene(std::span<const std::uint8_t> bytes, const ReadOptions& options) {
  if (bytes.empty()) return fail(Errc::malformed_input, "the input is empty");
  try {
    if (starts_with(bytes, "glTF")) return check_triangles(read_gltf(bytes, InputFormat::glb, options));
    if (starts_with(bytes, "DRACO")) return check_triangles(read_drc(bytes, options));
    if (first_text_byte(bytes) == '{') {
      const std::size_t skip = starts_with(bytes, "\xEF\xBB\xBF") ? 3 : 0;
      return check_triangles(read_gltf(bytes.subspan(skip), InputFormat::gltf, options));
    }
  } catch (const std::bad_alloc&) {
    return fail(Errc::too_large, "out of memory while reading the input");
  } catch (const std::exception& e) {
    return fail(Errc::malformed_input, std::string("the input could not be read: ") + e.what());
  }
  return fail(Errc::malformed_input, "unknown format: expected GLB, glTF JSON or a Draco bitstream");
}

}  // namespace unfold
