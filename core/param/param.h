#pragma once
//! Parameterization methods behind one interface: each takes a Chart and its own options struct and
//! returns a ChartUv. A job picks one by name; `MethodOptions` mirrors the JSON `oneOf` on "method".

#include <string_view>
#include <variant>

#include "common/result.h"
#include "common/run_context.h"
#include "mesh/chart.h"
#include "param/lscm.h"

namespace unfold {

using MethodOptions = std::variant<LscmOptions>;

//! The method's name as used in requests ("lscm", ...).
std::string_view method_name(const MethodOptions& options);

//! Default options of the method with that name, or invalid_argument naming the known methods.
Result<MethodOptions> method_from_name(std::string_view name);

//! Runs the chosen method. Preconditions of every method: the chart is a disc with >= 1 triangle.
Result<ChartUv> parameterize(const Chart& chart, const MethodOptions& options, RunContext& run);

}  // namespace unfold
