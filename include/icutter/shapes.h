// Simple shapes made by code, whose geometry is known (tests, benchmarks).
// All are outward-oriented with counter-clockwise triangles.
#pragma once

#include "icutter/mesh.h"

#include <functional>

namespace icutter {

// Subdivided icosahedron projected to the sphere: 10 * 4^s + 2 vertices.
Mesh icosphere(double radius, int subdivisions);

// Cylinder around the z axis from z = -height/2 to height/2; `around` vertices per ring,
// `along` rings. capped: closed with a fan at each end.
Mesh cylinder(double radius, double height, int around, int along, bool capped);

// Height field z = height(x, y) over the square [-size/2, size/2]^2 with n by n vertices
// (an open surface, normals toward +z).
Mesh grid_surface(int n, double size, const std::function<double(double, double)>& height);

// Loop-style midpoint subdivision (no smoothing): each triangle into four, shared edge
// midpoints. Keeps input_face (each child maps to its parent's input face).
Mesh subdivide_midpoint(const Mesh& mesh);

}  // namespace icutter
