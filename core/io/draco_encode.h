#pragma once
//! One re-indexed primitive encoded as a KHR_draco_mesh_compression bitstream (internal header).

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "common/result.h"
#include "io/document.h"
#include "io/scene.h"

namespace unfold {

struct DracoEncoded {
  std::vector<std::uint8_t> bytes;             //!< the bitstream (a bufferView of the output)
  std::map<std::string, int> attribute_ids;    //!< glTF attribute name -> Draco unique id
  std::uint32_t points = 0;                    //!< vertices after decoding (the accessors' count)
  std::uint32_t faces = 0;                     //!< triangles after decoding
};

//! Encodes the attributes (one element per vertex, all of the same count) and triangles with Edgebreaker.
//! Float POSITION, NORMAL, TEXCOORD_n and COLOR_n are quantized to the option's bits; every other attribute
//! (integer data, generic floats such as WEIGHTS_n or TANGENT) is kept losslessly.
Result<DracoEncoded> encode_draco(const std::vector<NamedAttribute>& attributes,
                                  const std::vector<std::uint32_t>& indices, const DracoOptions& options);

}  // namespace unfold
