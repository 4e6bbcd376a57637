#include "pipeline/job_options.h"

#include <charconv>
#include <optional>
#include <string_view>
#include <type_traits>

#include <nlohmann/json.hpp>

namespace unfold {
namespace {

using nlohmann::json;

constexpr int kMinResolution = 16, kMaxResolution = 8192;
constexpr int kMaxPadding = 64, kMaxUvSet = 7;

std::unexpected<Error> bad_option(std::string_view key, std::string_view expected, const json& got) {
  return fail(Errc::invalid_argument,
              "option '" + std::string(key) + "' must be " + std::string(expected) + ", got " + got.dump());
}

Result<int> integer_in(const json& value, std::string_view key, int lo, int hi) {
  const std::string expected = "an integer from " + std::to_string(lo) + " to " + std::to_string(hi);
  if (!value.is_number_integer()) return bad_option(key, expected, value);
  const auto n = value.get<long long>();
  if (n < lo || n > hi) return bad_option(key, expected, value);
  return static_cast<int>(n);
}

Status parse_method(const json& value, JobOptions& options) {
  if (!value.is_string()) return bad_option("method", "a method name such as \"lscm\"", value);
  auto method = method_from_name(value.get<std::string>());
  if (!method) return std::unexpected(method.error());
  options.method = *method;
  return {};
}

//! The options that only some methods take, held until every key is read (keys arrive sorted, so "boundary"
//! comes before "method").
struct MethodSpecific {
  std::optional<BoundaryShape> boundary;
};

Status parse_boundary(const json& value, MethodSpecific& specific) {
  if (value == "circle") specific.boundary = BoundaryShape::circle;
  else if (value == "square") specific.boundary = BoundaryShape::square;
  else return bad_option("boundary", "\"circle\" or \"square\"", value);
  return {};
}

template <class T>
constexpr bool kHasBoundary = std::is_same_v<T, TutteOptions> || std::is_same_v<T, FloaterOptions> ||
                              std::is_same_v<T, HarmonicOptions>;

//! The method's boundary shape, or nullopt for methods without a fixed boundary.
std::optional<BoundaryShape> boundary_of(const MethodOptions& method) {
  return std::visit(
      [](const auto& o) -> std::optional<BoundaryShape> {
        if constexpr (kHasBoundary<std::decay_t<decltype(o)>>) return o.boundary;
        else return std::nullopt;
      },
      method);
}

Status apply_method_specific(const MethodSpecific& specific, JobOptions& options) {
  if (!specific.boundary) return {};
  return std::visit(
      [&](auto& o) -> Status {
        if constexpr (kHasBoundary<std::decay_t<decltype(o)>>) {
          o.boundary = *specific.boundary;
          return {};
        } else {
          return fail(Errc::invalid_argument,
                      "option 'boundary' applies to the methods tutte, floater and harmonic, not " +
                          std::string(method_name(options.method)));
        }
      },
      options.method);
}

Status parse_uv_set(const json& value, JobOptions& options) {
  if (value.is_string() && value.get<std::string>() == "auto") {
    options.output.uv_set = -1;
    return {};
  }
  auto index = integer_in(value, "uv_set", 0, kMaxUvSet);
  if (!index) return bad_option("uv_set", "\"auto\" or an integer from 0 to 7", value);
  options.output.uv_set = *index;
  return {};
}

Status parse_format(const json& value, JobOptions& options) {
  if (value == "glb") options.output.container = OutputContainer::glb;
  else if (value == "gltf") options.output.container = OutputContainer::gltf_embedded;
  else return bad_option("format", "\"glb\" or \"gltf\"", value);
  return {};
}

Status parse_key(const std::string& key, const json& value, JobOptions& options, MethodSpecific& specific) {
  if (key == "method") return parse_method(value, options);
  if (key == "boundary") return parse_boundary(value, specific);
  if (key == "uv_set") return parse_uv_set(value, options);
  if (key == "format") return parse_format(value, options);
  if (key == "resolution") {
    auto n = integer_in(value, key, kMinResolution, kMaxResolution);
    if (!n) return std::unexpected(n.error());
    options.pack.resolution = *n;
    return {};
  }
  if (key == "padding") {
    auto n = integer_in(value, key, 0, kMaxPadding);
    if (!n) return std::unexpected(n.error());
    options.pack.padding = *n;
    return {};
  }
  return fail(Errc::invalid_argument,
              "unknown option '" + key + "' (known: method, boundary, resolution, padding, uv_set, format)");
}

// A query/flag string as the JSON value its key takes: integers for the numeric keys, else the string.
json typed_value(const std::string& key, const std::string& text) {
  const bool numeric = key == "resolution" || key == "padding" || (key == "uv_set" && text != "auto");
  if (!numeric) return text;
  long long n = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), n);
  if (ec != std::errc() || end != text.data() + text.size()) return text;  // reported by the typed parser
  return n;
}

}  // namespace

Result<JobOptions> parse_job_options(const json& object) {
  if (!object.is_object()) return fail(Errc::invalid_argument, "options must be a JSON object");
  JobOptions options;
  MethodSpecific specific;
  for (const auto& [key, value] : object.items())
    UNFOLD_RETURN_IF_ERROR(parse_key(key, value, options, specific));
  UNFOLD_RETURN_IF_ERROR(apply_method_specific(specific, options));
  if (options.pack.resolution <= 2 * options.pack.padding + 2)
    return fail(Errc::invalid_argument, "option 'padding' leaves no room at this 'resolution'");
  return options;
}

Result<JobOptions> parse_job_options(const std::map<std::string, std::string>& pairs) {
  json object = json::object();
  for (const auto& [key, text] : pairs) object[key] = typed_value(key, text);
  return parse_job_options(object);
}

json to_json(const JobOptions& options) {
  json uv_set = options.output.uv_set < 0 ? json("auto") : json(options.output.uv_set);
  json out = {
      {"method", std::string(method_name(options.method))},
      {"resolution", options.pack.resolution},
      {"padding", options.pack.padding},
      {"uv_set", uv_set},
      {"format", options.output.container == OutputContainer::glb ? "glb" : "gltf"},
  };
  if (const auto boundary = boundary_of(options.method))
    out["boundary"] = *boundary == BoundaryShape::square ? "square" : "circle";
  return out;
}

}  // namespace unfold
