#pragma once
//! The boundary curves of boundary first flattening (`bff`): a closed polygon built from target exterior
//! angles and edge lengths, with the smallest length change that makes it close (Sawhney & Crane 2017,
//! section 4.1), and the polygon inscribed in a circle with given chord lengths (the `disk` boundary).
//! Exposed so that tests can check the construction's own invariants.

#include <Eigen/Core>
#include <vector>

#include "common/result.h"

namespace unfold::param_detail {

//! Vertex k of the polygon for a loop of n vertices, edge k running from vertex k to vertex k+1 (mod n).
//! `exterior_angles[k]` is the turn at vertex k (from edge k-1 to edge k) and must sum to 2 pi;
//! `target_lengths[k]` the wished length of edge k and `metric_lengths[k] > 0` its weight: the lengths are
//! changed by the minimizer of sum (l_k - target_k)^2 / metric_k under the closure constraint, so edge k's
//! change is metric_k (a cos phi_k + b sin phi_k), phi_k its direction. Edge 0 points along +x, vertex 0 sits
//! at the origin. unprocessable when the tangents span no plane or an adjusted length is not positive.
Result<std::vector<Eigen::Vector2d>> closed_curve(const std::vector<double>& exterior_angles,
                                                  const std::vector<double>& target_lengths,
                                                  const std::vector<double>& metric_lengths);

//! The n >= 3 vertices of a polygon inscribed in a circle about the origin whose chords have the given
//! lengths (all > 0), counter-clockwise, vertex 0 on +x. When no such polygon contains the centre (one chord
//! longer than the others together allow), the vertices are spread on the unit circle by arc length instead.
std::vector<Eigen::Vector2d> inscribed_polygon(const std::vector<double>& chord_lengths);

//! Exterior angles of the inscribed polygon with those chord lengths (what `inscribed_polygon` builds).
std::vector<double> inscribed_exterior_angles(const std::vector<double>& chord_lengths);

}  // namespace unfold::param_detail
