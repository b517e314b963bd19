// Mitsuba 3's `sdfgrid` shape (src/shapes/sdfgrid.cpp there): a signed distance function sampled
// on an nx x ny x nz grid whose samples span [0, 1]^3 of the shape's frame (sample (i, j, k) at
// (i / (nx - 1), j / (ny - 1), k / (nz - 1))), trilinear between them and clamped outside; the
// surface is where it is 0, outward where it grows. Each voxel the surface can cross (its eight
// samples not all of one strict sign) is one primitive: along a ray the trilinear function is a
// cubic, whose first root in the voxel is the hit (Hansson-Soderlund, Evans and Akenine-Moller
// 2022, "Ray Tracing of Signed Distance Function Grids", JCGT 11(3), section 3; the cubic split
// at its extrema as Marmitt et al. 2004 do, then refined by bisection in double).
//
// The geometric normal is the gradient of the trilinear function in the voxel that holds the
// point; the shading normal, `normals` = smooth (Mitsuba's default), blends the normalised
// gradients of the eight voxels around the nearest sample with trilinear weights (the paper's
// section 5), `analytic` keeps the geometric one. Both go to world by the inverse transpose.
// No uv (0, 0), as Mitsuba's, and it cannot emit.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "renderer/math.h"

namespace darkroom {

using Imath::M44d;
using Imath::V3d;

struct SdfGridData {
  int nx = 2, ny = 2, nz = 2;
  std::vector<float> values;  // x fastest, then y, then z (the order of Mitsuba's .vol files)
  // The voxels the surface may cross, each as x + (nx - 1) (y + (ny - 1) z).
  std::vector<std::uint32_t> voxels;
  float at(int i, int j, int k) const {
    return values[std::size_t(i) + std::size_t(nx) * (std::size_t(j) + std::size_t(ny) * k)];
  }
};

struct SdfGrid {
  std::shared_ptr<const SdfGridData> grid;
  M44f to_world, to_object;  // [0, 1]^3 <-> world (row vectors)
  bool smooth_normals = true;
};

// Mitsuba's grid volume file (.vol: "VOL", version 3, encoding 1 = float32, resolution, one
// channel, a bounding box Mitsuba's sdfgrid does not use, then the values). nullopt with `error`
// set when the file cannot be read or is not such a grid (at least 2 samples along each axis).
std::optional<SdfGridData> read_sdf_grid_file(const std::string& path, std::string& error);
// The grid with its list of voxels filled in; nullopt when no voxel holds the surface.
std::optional<SdfGridData> make_sdf_grid_data(int nx, int ny, int nz, std::vector<float> values);

// The trilinear function at a point of the grid's frame (clamped to [0, 1]^3), and its gradient
// in voxel v's trilinear piece (Mitsuba's voxel_grad: its differences across the voxel at p's
// other two coordinates), in the frame's units.
double sdf_value(const SdfGridData& grid, const V3d& p);
V3d sdf_voxel_gradient(const SdfGridData& grid, const V3d& p, int vx, int vy, int vz);
// The geometric normal (unnormalised gradient in the voxel holding p) and the smooth normal,
// both in the grid's frame.
V3d sdf_gradient(const SdfGridData& grid, const V3d& p);
V3d sdf_smooth_normal(const SdfGridData& grid, const V3d& p);

// The world box of primitive (voxel) `primitive`, and of the whole grid.
void sdf_voxel_bounds(const SdfGrid& sdf, std::uint32_t primitive, V3f& lo, V3f& hi);
void sdf_grid_bounds(const SdfGrid& sdf, V3f& lo, V3f& hi);
// The first hit t in (0, t_max) of o + t d inside voxel `primitive`.
bool intersect_sdf_voxel(const SdfGrid& sdf, std::uint32_t primitive, const V3f& o, const V3f& d,
                         float t_max, float& t);
// The same by marching the ray through every voxel in order (the exact reference path: no
// voxel list, no Embree), for the tests.
bool intersect_sdf_grid_reference(const SdfGrid& sdf, const V3f& o, const V3f& d, float t_max,
                                  float& t);

}  // namespace darkroom
