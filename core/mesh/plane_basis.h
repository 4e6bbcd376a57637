#pragma once
//! An orthonormal basis of the plane across a unit normal, shared by everything that lays a flat chart into
//! its own plane (planar projection, halving a planar chart), so that they agree on the coordinates.

#include <cmath>
#include <utility>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace unfold {

//! (u, v) with u x v = n: u lies across the normal's smallest component, so it is never degenerate.
//! Precondition: n has unit length.
inline std::pair<Eigen::Vector3d, Eigen::Vector3d> plane_basis(const Eigen::Vector3d& n) {
  int axis = 0;
  for (int k = 1; k < 3; ++k)
    if (std::abs(n[k]) < std::abs(n[axis])) axis = k;
  const Eigen::Vector3d u = n.cross(Eigen::Vector3d::Unit(axis)).normalized();
  return {u, n.cross(u)};
}

}  // namespace unfold
