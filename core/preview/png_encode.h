#pragma once
//! PNG encoding of an RGBA image (stb_image_write, in memory): the preview's wire format.

#include <cstdint>
#include <vector>

#include "common/result.h"
#include "preview/uv_preview.h"

namespace unfold {

//! The PNG file of `image`; invalid_argument for an empty or inconsistent image, internal if stb fails.
Result<std::vector<std::uint8_t>> encode_png(const Image& image);

}  // namespace unfold
