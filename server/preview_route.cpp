// GET /v1/jobs/{id}/preview.png: the finished job's UV layout as a PNG, drawn at its atlas resolution (or at
// ?size=, capped by RouteContext::max_preview_size); every primitive overlaid, or only ?primitive=N.
#include <charconv>
#include <string>

#include "io/scene.h"
#include "preview/png_encode.h"
#include "preview/uv_layout.h"
#include "preview/uv_preview.h"
// httplib (through http_reply.h) after the core headers: <resolv.h> breaks Eigen.
#include "http_reply.h"
#include "stream_routes.h"

namespace unfold::server {
namespace {

constexpr int kDefaultSize = 1024;  //!< when the stored options name no resolution

//! ?size=N, else the job's atlas resolution; both capped at `cap`. invalid_argument for a bad size.
Result<int> preview_size(const httplib::Request& req, const nlohmann::json& options, int cap) {
  int size = options.is_object() ? options.value("resolution", kDefaultSize) : kDefaultSize;
  if (req.has_param("size")) {
    const std::string text = req.get_param_value("size");
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), size);
    if (ec != std::errc() || end != text.data() + text.size() || size < 16)
      return fail(Errc::invalid_argument, "size must be an integer of at least 16", "/size");
  }
  return std::min(size, cap);
}

//! What to draw: the UV set each primitive got (metrics.json records it; else the stored uv_set option, or
//! the highest set for "auto"), and ?primitive= (default all).
Result<PreviewLayoutOptions> layout_options(const httplib::Request& req, const nlohmann::json& options,
                                            const nlohmann::json& metrics) {
  PreviewLayoutOptions out;
  int fallback = -1;
  if (options.is_object())
    if (const auto it = options.find("uv_set"); it != options.end() && it->is_number_integer())
      fallback = it->get<int>();
  if (metrics.is_object())
    if (const auto it = metrics.find("primitives"); it != metrics.end() && it->is_array())
      for (const auto& primitive : *it)
        out.uv_sets.push_back(primitive.is_object() && primitive.contains("uv_set") &&
                                      primitive["uv_set"].is_number_integer()
                                  ? primitive["uv_set"].get<int>()
                                  : fallback);
  if (out.uv_sets.empty() && fallback >= 0) out.uv_sets.assign(1, fallback);
  if (req.has_param("primitive")) {
    const std::string text = req.get_param_value("primitive");
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), out.primitive);
    if (ec != std::errc() || end != text.data() + text.size() || out.primitive < 0)
      return fail(Errc::invalid_argument, "primitive must be a non-negative integer", "/primitive");
  }
  return out;
}

Result<std::vector<std::uint8_t>> render(const std::string& bytes, const PreviewLayoutOptions& what,
                                         int size) {
  const auto* data = reinterpret_cast<const std::uint8_t*>(bytes.data());
  auto scene = read_scene({data, bytes.size()}, ReadOptions{});
  if (!scene) return std::unexpected(scene.error());
  auto layout = preview_layout(*scene, what);
  if (!layout) return std::unexpected(layout.error());
  PreviewOptions options;
  options.size = size;
  RunContext run;
  auto image = draw_uv_preview(*layout, options, run);
  if (!image) return std::unexpected(image.error());
  return encode_png(*image);
}

void get_preview(const RouteContext& context, const httplib::Request& req, httplib::Response& res) {
  const auto status = job_of_path(context, req, res);
  if (!status) return;
  if (auto error = unless_succeeded(*status)) return send_error(res, *error);
  const auto options = context.store.read_options(status->id);
  const nlohmann::json stored = options ? *options : nlohmann::json();
  const auto size = preview_size(req, stored, context.max_preview_size);
  if (!size) return send_error(res, api_error(size.error()));
  auto result = context.store.read_result(status->id);
  if (!result) return send_error(res, api_error(result.error()));
  const auto metrics = context.store.read_metrics(status->id);
  const auto what = layout_options(req, stored, metrics ? *metrics : nlohmann::json());
  if (!what) return send_error(res, api_error(what.error()));
  auto png = render(result->bytes, *what, *size);
  if (!png && png.error().code == Errc::invalid_argument) return send_error(res, api_error(png.error()));
  if (!png) {
    // The result is ours, so a failure to read it back is the server's.
    const Error error{Errc::internal, "cannot draw the preview: " + png.error().message, {}};
    return send_error(res, api_error(error));
  }
  res.status = kStatusOk;
  context.state->metrics.add_bytes_out(png->size());
  res.set_header("Cache-Control", "private, max-age=3600");
  res.set_content(std::string(png->begin(), png->end()), "image/png");
}

}  // namespace

void install_preview_route(httplib::Server& http, const RouteContext& context) {
  const RouteContext* ctx = &context;
  http.Get("/v1/jobs/([^/]+)/preview\\.png", [ctx](const httplib::Request& req, httplib::Response& res) {
    try {
      get_preview(*ctx, req, res);
    } catch (...) {
      send_error(res, api_error(Error{Errc::internal, "unexpected failure", {}}));
    }
  });
}

}  // namespace unfold::server
