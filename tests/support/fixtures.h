#pragma once
//! Procedural meshes for tests: small, exact, and with known answers.

#include <cstddef>

#include "mesh/mesh.h"

namespace unfold::fixtures {

//! n x m quads in the z = 0 plane over [0, w] x [0, h], each split into two triangles (CCW seen from +z).
TriangleMesh grid_plane(int n, int m, double w = 1.0, double h = 1.0);

//! grid_plane(n, n) over [0,1]^2 with the cells of the middle `hole` x `hole` block removed (n - hole even):
//! a flat ring, which growth alone cannot keep as one disc chart. Unused vertices stay in the mesh.
TriangleMesh flat_ring(int n, int hole);

//! A patch of a cylinder of radius r: `angle` radians around the z axis, height h, n x m quads.
//! Developable: it unrolls isometrically to a (angle * r) x h rectangle.
TriangleMesh cylinder_patch(int n, int m, double r, double angle, double h);

//! The unit cube [-1,1]^3 with each face an n x n grid; vertices shared between faces (welded).
TriangleMesh cube(int n = 1);

//! A closed UV sphere of radius r with `rings` latitude bands and `segments` longitude segments.
TriangleMesh uv_sphere(int rings, int segments, double r = 1.0);

//! A closed torus (major radius R, minor r) with n x m quads.
TriangleMesh torus(int n, int m, double R = 1.0, double r = 0.35);

//! The upper hemisphere (z >= 0) of a unit sphere, `rings` bands from pole to equator: an open disc.
TriangleMesh hemisphere(int rings, int segments);

//! `count` separate quads (2 triangles each, no shared vertex), laid out on a grid: many small components.
TriangleMesh separate_quads(std::size_t count);

}  // namespace unfold::fixtures
