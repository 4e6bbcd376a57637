#pragma once
//! The minimum-area bounding rectangle of a 2D point set: convex hull, then one candidate per hull edge
//! (rotating calipers), since the optimal rectangle has a side collinear with a hull edge.

#include <vector>

#include <Eigen/Core>

namespace unfold {

//! Counter-clockwise convex hull without collinear points (Andrew's monotone chain); fewer than 3 points
//! when the input is degenerate (empty, a point, or collinear).
std::vector<Eigen::Vector2d> convex_hull(std::vector<Eigen::Vector2d> points);

//! Rotation (radians) that makes the minimum-area rectangle of `points` axis-aligned and at least as wide as
//! tall. 0 for degenerate input other than collinear points (those are turned onto the x axis).
double min_area_rotation(const std::vector<Eigen::Vector2d>& points);

}  // namespace unfold
