#pragma once
//! Packing: place flattened charts in the unit square, `padding` texels apart and from the border.

#include <vector>

#include <Eigen/Core>

#include "common/result.h"
#include "common/run_context.h"

namespace unfold {

struct PackOptions {
  int resolution = 1024;  //!< texels along one side of the atlas; padding is measured at this resolution
  int padding = 2;        //!< empty texels kept between charts and between a chart and the border
};

//! One chart to place: its UV points in 3D length units (all charts at one common scale).
struct PackChart {
  std::vector<Eigen::Vector2d> points;
};

//! uv' = scale * R(rotation) * uv + translation, the same scale for every chart.
struct Placement {
  double rotation = 0.0;  //!< radians
  Eigen::Vector2d translation = Eigen::Vector2d::Zero();
  Eigen::Vector2d apply(const Eigen::Vector2d& uv, double scale) const;
};

struct PackResult {
  std::vector<Placement> placements;  //!< one per input chart, same order
  double scale = 1.0;                 //!< common scale from chart units to UV units
  double efficiency = 0.0;            //!< sum of placed bounding-box areas over the unit square (packer's view)
};

//! Rotates each chart to its minimum-area bounding box, then places the boxes with a skyline packer,
//! choosing the largest common scale that fits. Deterministic. Precondition: resolution > 2*padding + 1.
Result<PackResult> pack(const std::vector<PackChart>& charts, const PackOptions& options, RunContext& run);

}  // namespace unfold
