#pragma once
//! A chart after flattening and before packing.

#include <cmath>

#include "mesh/chart.h"
#include "param/chart_util.h"

namespace unfold {

//! A flattened chart: the chart and its UVs in 3D length units of the primitive's object space.
struct FlatChart {
  Chart chart;
  ChartUv uv;
};

//! The UV area of the chart's triangles (unsigned, summed).
inline double uv_area(const FlatChart& flat) {
  double area = 0.0;
  for (const Triangle& t : flat.chart.triangles)
    area += 0.5 * std::abs(param_detail::twice_signed_uv_area(flat.uv.uv, t));
  return area;
}

}  // namespace unfold
