#include "io/accessor.h"

#include <algorithm>
#include <cstring>

namespace unfold {

std::size_t component_size(int component_type) {
  switch (component_type) {
    case kByte:
    case kUnsignedByte:
      return 1;
    case kShort:
    case kUnsignedShort:
      return 2;
    case kUnsignedInt:
    case kFloat:
      return 4;
    default:
      return 0;
  }
}

int type_components(const std::string& type) {
  if (type == "SCALAR") return 1;
  if (type == "VEC2") return 2;
  if (type == "VEC3") return 3;
  if (type == "VEC4") return 4;
  if (type == "MAT2") return 4;
  if (type == "MAT3") return 9;
  if (type == "MAT4") return 16;
  return 0;
}

std::size_t AttributeData::component_size() const { return unfold::component_size(component_type); }

double AttributeData::raw(std::size_t i, int c) const {
  const std::uint8_t* p = bytes.data() + i * element_size() + static_cast<std::size_t>(c) * component_size();
  switch (component_type) {
    case kByte:
      return static_cast<std::int8_t>(*p);
    case kUnsignedByte:
      return *p;
    case kShort: {
      std::int16_t v;
      std::memcpy(&v, p, 2);
      return v;
    }
    case kUnsignedShort: {
      std::uint16_t v;
      std::memcpy(&v, p, 2);
      return v;
    }
    case kUnsignedInt: {
      std::uint32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    default: {
      float v;
      std::memcpy(&v, p, 4);
      return v;
    }
  }
}

double AttributeData::value(std::size_t i, int c) const {
  const double r = raw(i, c);
  if (!normalized) return r;
  switch (component_type) {
    case kByte:
      return std::max(r / 127.0, -1.0);
    case kUnsignedByte:
      return r / 255.0;
    case kShort:
      return std::max(r / 32767.0, -1.0);
    case kUnsignedShort:
      return r / 65535.0;
    case kUnsignedInt:
      return r / 4294967295.0;
    default:
      return r;
  }
}

Result<std::optional<std::uint64_t>> json_index(const nlohmann::json& object, const char* key,
                                                const std::string& pointer) {
  if (!object.is_object()) return fail(Errc::malformed_input, "expected a JSON object", pointer);
  auto it = object.find(key);
  if (it == object.end()) return std::optional<std::uint64_t>{};
  // Parsed non-negative integers are "unsigned"; integers set from C++ code may be signed.
  const bool non_negative =
      it->is_number_unsigned() || (it->is_number_integer() && it->get<std::int64_t>() >= 0);
  if (!non_negative)
    return fail(Errc::malformed_input, std::string("'") + key + "' must be a non-negative integer",
                pointer + "/" + key);
  return std::optional<std::uint64_t>{it->get<std::uint64_t>()};
}

namespace {

using Buffers = std::vector<std::vector<std::uint8_t>>;

//! A checked slice of a buffer: [data, data + size) and the view's stride (0 = tightly packed).
struct ViewSlice {
  const std::uint8_t* data = nullptr;
  std::uint64_t size = 0;
  std::uint64_t stride = 0;
};

Result<ViewSlice> view_slice(const nlohmann::json& gltf, const Buffers& buffers, std::uint64_t index) {
  const std::string pointer = "/bufferViews/" + std::to_string(index);
  const auto& views = gltf.contains("bufferViews") ? gltf["bufferViews"] : nlohmann::json();
  if (!views.is_array() || index >= views.size())
    return fail(Errc::malformed_input, "bufferView " + std::to_string(index) + " does not exist", pointer);
  const auto& view = views[index];
  auto buffer = json_index(view, "buffer", pointer);
  if (!buffer) return std::unexpected(buffer.error());
  if (!*buffer) return fail(Errc::malformed_input, "bufferView has no buffer", pointer);
  if (**buffer >= buffers.size())
    return fail(Errc::malformed_input, "buffer " + std::to_string(**buffer) + " does not exist",
                pointer + "/buffer");
  auto offset = json_index(view, "byteOffset", pointer);
  if (!offset) return std::unexpected(offset.error());
  auto length = json_index(view, "byteLength", pointer);
  if (!length) return std::unexpected(length.error());
  if (!*length) return fail(Errc::malformed_input, "bufferView has no byteLength", pointer);
  auto stride = json_index(view, "byteStride", pointer);
  if (!stride) return std::unexpected(stride.error());
  const auto& bytes = buffers[**buffer];
  const std::uint64_t begin = offset->value_or(0);
  if (begin > bytes.size() || **length > bytes.size() - begin)
    return fail(Errc::malformed_input,
                "bufferView exceeds its buffer (" + std::to_string(bytes.size()) + " bytes)", pointer);
  return ViewSlice{bytes.data() + begin, **length, stride->value_or(0)};
}

//! Copies `count` elements of `element` bytes from a view at `offset` with the view's stride into `out`.
Status copy_elements(const ViewSlice& view, std::uint64_t offset, std::uint64_t count, std::size_t element,
                     std::uint8_t* out, const std::string& pointer) {
  const std::uint64_t stride = view.stride ? view.stride : element;
  if (stride < element)
    return fail(Errc::malformed_input, "byteStride is smaller than the element size", pointer);
  if (count == 0) return {};
  if (offset > view.size || (count - 1) > (view.size - offset) / stride ||
      (count - 1) * stride + element > view.size - offset)
    return fail(Errc::malformed_input, "accessor data exceeds its bufferView", pointer);
  for (std::uint64_t i = 0; i < count; ++i)
    std::memcpy(out + i * element, view.data + offset + i * stride, element);
  return {};
}

Status apply_sparse(const nlohmann::json& gltf, const Buffers& buffers, const nlohmann::json& sparse,
                    AttributeData& data, const std::string& pointer) {
  auto count = json_index(sparse, "count", pointer);
  if (!count) return std::unexpected(count.error());
  if (!*count || **count == 0 || **count > data.count)
    return fail(Errc::malformed_input, "sparse count out of range", pointer + "/count");
  if (!sparse.contains("indices") || !sparse.contains("values"))
    return fail(Errc::malformed_input, "sparse accessor needs indices and values", pointer);
  const auto& indices = sparse["indices"];
  const auto& values = sparse["values"];
  const std::string ip = pointer + "/indices", vp = pointer + "/values";
  auto iview_index = json_index(indices, "bufferView", ip);
  if (!iview_index) return std::unexpected(iview_index.error());
  auto vview_index = json_index(values, "bufferView", vp);
  if (!vview_index) return std::unexpected(vview_index.error());
  if (!*iview_index || !*vview_index)
    return fail(Errc::malformed_input, "sparse data needs bufferViews", pointer);
  auto ioffset = json_index(indices, "byteOffset", ip);
  if (!ioffset) return std::unexpected(ioffset.error());
  auto voffset = json_index(values, "byteOffset", vp);
  if (!voffset) return std::unexpected(voffset.error());
  const int itype = indices.value("componentType", 0);
  if (itype != kUnsignedByte && itype != kUnsignedShort && itype != kUnsignedInt)
    return fail(Errc::malformed_input, "invalid sparse index componentType", ip + "/componentType");
  auto iview = view_slice(gltf, buffers, **iview_index);
  if (!iview) return std::unexpected(iview.error());
  auto vview = view_slice(gltf, buffers, **vview_index);
  if (!vview) return std::unexpected(vview.error());
  iview->stride = 0;
  vview->stride = 0;
  const std::size_t isize = component_size(itype);
  std::vector<std::uint8_t> raw_indices(**count * isize);
  std::vector<std::uint8_t> raw_values(**count * data.element_size());
  UNFOLD_RETURN_IF_ERROR(copy_elements(*iview, ioffset->value_or(0), **count, isize, raw_indices.data(), ip));
  UNFOLD_RETURN_IF_ERROR(
      copy_elements(*vview, voffset->value_or(0), **count, data.element_size(), raw_values.data(), vp));
  for (std::uint64_t k = 0; k < **count; ++k) {
    std::uint32_t target = 0;
    std::memcpy(&target, raw_indices.data() + k * isize, isize);  // little-endian hosts only
    if (target >= data.count) return fail(Errc::malformed_input, "sparse index out of range", ip);
    std::memcpy(data.bytes.data() + std::size_t{target} * data.element_size(),
                raw_values.data() + k * data.element_size(), data.element_size());
  }
  return {};
}

}  // namespace

Result<std::span<const std::uint8_t>> buffer_view_bytes(const nlohmann::json& gltf, const Buffers& buffers,
                                                        std::uint64_t index) {
  auto view = view_slice(gltf, buffers, index);
  if (!view) return std::unexpected(view.error());
  return std::span<const std::uint8_t>(view->data, view->size);
}

Result<AttributeData> read_accessor(const nlohmann::json& gltf, const Buffers& buffers, std::uint64_t index,
                                    std::uint64_t max_count) {
  const std::string pointer = "/accessors/" + std::to_string(index);
  const auto& accessors = gltf.contains("accessors") ? gltf["accessors"] : nlohmann::json();
  if (!accessors.is_array() || index >= accessors.size())
    return fail(Errc::malformed_input, "accessor " + std::to_string(index) + " does not exist", pointer);
  const auto& accessor = accessors[index];
  if (!accessor.is_object()) return fail(Errc::malformed_input, "accessor is not an object", pointer);
  AttributeData data;
  const auto ct = accessor.find("componentType");
  const auto ty = accessor.find("type");
  if (ct == accessor.end() || !ct->is_number_integer() || component_size(ct->get<int>()) == 0)
    return fail(Errc::malformed_input, "invalid componentType", pointer + "/componentType");
  if (ty == accessor.end() || !ty->is_string() || type_components(ty->get<std::string>()) == 0)
    return fail(Errc::malformed_input, "invalid accessor type", pointer + "/type");
  data.component_type = ct->get<int>();
  data.type = ty->get<std::string>();
  data.components = type_components(data.type);
  if (data.type.starts_with("MAT") && data.component_size() < 4)
    return fail(Errc::unsupported, "matrix accessors with 8/16-bit components are not supported", pointer);
  if (auto n = accessor.find("normalized"); n != accessor.end()) {
    if (!n->is_boolean())
      return fail(Errc::malformed_input, "'normalized' must be a boolean", pointer + "/normalized");
    data.normalized = n->get<bool>();
  }
  auto count = json_index(accessor, "count", pointer);
  if (!count) return std::unexpected(count.error());
  if (!*count) return fail(Errc::malformed_input, "accessor has no count", pointer);
  if (**count > max_count)
    return fail(Errc::too_large, "accessor count " + std::to_string(**count) + " exceeds the limit", pointer);
  data.count = static_cast<std::uint32_t>(**count);
  auto view_index = json_index(accessor, "bufferView", pointer);
  if (!view_index) return std::unexpected(view_index.error());
  auto offset = json_index(accessor, "byteOffset", pointer);
  if (!offset) return std::unexpected(offset.error());
  if (*view_index) {
    auto view = view_slice(gltf, buffers, **view_index);
    if (!view) return std::unexpected(view.error());
    // Bounds are checked before the allocation.
    const std::uint64_t stride = view->stride ? view->stride : data.element_size();
    if (data.count > 0 && (data.count - 1) > view->size / std::max<std::uint64_t>(stride, 1))
      return fail(Errc::malformed_input, "accessor data exceeds its bufferView", pointer);
    data.bytes.resize(std::size_t{data.count} * data.element_size());
    UNFOLD_RETURN_IF_ERROR(copy_elements(*view, offset->value_or(0), data.count, data.element_size(),
                                         data.bytes.data(), pointer));
  } else {
    if (std::uint64_t{data.count} * data.element_size() > max_count * 16)
      return fail(Errc::too_large, "accessor too large", pointer);
    data.bytes.assign(std::size_t{data.count} * data.element_size(), 0);
  }
  if (auto sparse = accessor.find("sparse"); sparse != accessor.end())
    UNFOLD_RETURN_IF_ERROR(apply_sparse(gltf, buffers, *sparse, data, pointer + "/sparse"));
  return data;
}

Result<std::vector<std::uint32_t>> read_indices(const nlohmann::json& gltf, const Buffers& buffers,
                                                std::uint64_t index, std::uint64_t max_count) {
  // Index lists may be 3x the vertex limit (unindexed-like meshes); bound them the same way.
  auto data = read_accessor(gltf, buffers, index, max_count * 3);
  if (!data) return std::unexpected(data.error());
  const std::string pointer = "/accessors/" + std::to_string(index);
  if (data->type != "SCALAR" || data->normalized ||
      (data->component_type != kUnsignedByte && data->component_type != kUnsignedShort &&
       data->component_type != kUnsignedInt))
    return fail(Errc::malformed_input, "indices must be unsigned 8/16/32-bit SCALAR", pointer);
  std::vector<std::uint32_t> out(data->count);
  for (std::uint32_t i = 0; i < data->count; ++i) out[i] = static_cast<std::uint32_t>(data->raw(i, 0));
  return out;
}

}  // namespace unfold
