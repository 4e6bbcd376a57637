#include "param/tutte.h"

#include "param/fixed_boundary.h"

namespace unfold {
namespace {

using param_detail::DirectedWeight;

//! Weight 1 per edge and direction: each of an edge's (one or two) triangles contributes a half.
std::vector<DirectedWeight> uniform_weights(const Chart& chart) {
  std::vector<DirectedWeight> w;
  w.reserve(6 * chart.triangles.size());
  for (const Triangle& t : chart.triangles)
    for (int k = 0; k < 3; ++k) {
      const VertexIndex i = t[k], j = t[(k + 1) % 3];
      w.push_back({i, j, 0.5});
      w.push_back({j, i, 0.5});
    }
  return w;
}

}  // namespace

Result<ChartUv> tutte(const Chart& chart, const TutteOptions& options, RunContext& run) {
  return param_detail::fixed_boundary_map(chart, options.boundary, options.preserve_area,
                                          param_detail::WeightSymmetry::symmetric, uniform_weights, "tutte",
                                          run);
}

namespace param_detail {
std::vector<DirectedWeight> tutte_weights(const Chart& chart) { return uniform_weights(chart); }
}  // namespace param_detail

}  // namespace unfold
