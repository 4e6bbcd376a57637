#include "param/param.h"

#include <string>
#include <type_traits>

namespace unfold {

std::string_view method_name(const MethodOptions& options) {
  return std::visit(
      [](const auto& o) -> std::string_view {
        using T = std::decay_t<decltype(o)>;
        if constexpr (std::is_same_v<T, LscmOptions>) return "lscm";
      },
      options);
}

Result<MethodOptions> method_from_name(std::string_view name) {
  if (name == "lscm") return MethodOptions{LscmOptions{}};
  return fail(Errc::invalid_argument, "unknown parameterization method '" + std::string(name) +
                                          "' (known: lscm)");
}

Result<ChartUv> parameterize(const Chart& chart, const MethodOptions& options, RunContext& run) {
  return std::visit(
      [&](const auto& o) -> Result<ChartUv> {
        using T = std::decay_t<decltype(o)>;
        if constexpr (std::is_same_v<T, LscmOptions>) return lscm(chart, o, run);
      },
      options);
}

}  // namespace unfold
