#include "renderer/shape/sdf_grid.h"

#include "renderer/scene.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>

namespace darkroom {

namespace {

V3d to_double(const V3f& v) { return V3d(v.x, v.y, v.z); }

M44d to_double(const M44f& m) {
  M44d r;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) r[i][j] = m[i][j];
  return r;
}

V3d resolution(const SdfGridData& g) { return V3d(g.nx - 1, g.ny - 1, g.nz - 1); }

// One axis of the trilinear lookup: the lower sample and the fraction, q clamped to the grid.
void axis_cell(double q, int n, int& i, double& f) {
  q = std::clamp(q, 0.0, double(n - 1));
  i = std::min(int(q), n - 2);
  f = q - i;
}

// The ray o + t d (the grid's frame) against voxel (vx, vy, vz): the cubic's coefficients in
// s = t - t_enter over [0, t_exit - t_enter]. False when the ray misses the voxel's box in
// [0, t_max].
struct VoxelSpan {
  double t_enter = 0, t_exit = 0;
  double c[4] = {0, 0, 0, 0};  // f(s) = c0 + c1 s + c2 s^2 + c3 s^3
};

bool voxel_span(const SdfGridData& g, int vx, int vy, int vz, const V3d& o, const V3d& d,
                double t_max, VoxelSpan& span) {
  // In the voxel's own unit cube.
  const V3d res = resolution(g);
  const double og[3] = {o.x * res.x - vx, o.y * res.y - vy, o.z * res.z - vz};
  const double dg[3] = {d.x * res.x, d.y * res.y, d.z * res.z};
  double t0 = 0, t1 = t_max;
  for (int a = 0; a < 3; ++a) {
    if (dg[a] == 0) {
      if (og[a] < 0 || og[a] > 1) return false;
      continue;
    }
    double ta = -og[a] / dg[a], tb = (1 - og[a]) / dg[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  if (!(t0 < t1)) return false;
  span.t_enter = t0;
  span.t_exit = t1;
  // f = a0 + a1 x + a2 y + a3 z + a4 xy + a5 xz + a6 yz + a7 xyz over the voxel's samples.
  const float s000 = g.at(vx, vy, vz), s100 = g.at(vx + 1, vy, vz), s010 = g.at(vx, vy + 1, vz),
              s110 = g.at(vx + 1, vy + 1, vz), s001 = g.at(vx, vy, vz + 1),
              s101 = g.at(vx + 1, vy, vz + 1), s011 = g.at(vx, vy + 1, vz + 1),
              s111 = g.at(vx + 1, vy + 1, vz + 1);
  const double a0 = s000, a1 = double(s100) - s000, a2 = double(s010) - s000,
               a3 = double(s001) - s000;
  const double a4 = double(s110) - s100 - s010 + s000, a5 = double(s101) - s100 - s001 + s000,
               a6 = double(s011) - s010 - s001 + s000;
  const double a7 = double(s111) - s110 - s101 - s011 + s100 + s010 + s001 - s000;
  const double x = og[0] + t0 * dg[0], y = og[1] + t0 * dg[1], z = og[2] + t0 * dg[2];
  const double dx = dg[0], dy = dg[1], dz = dg[2];
  span.c[0] = a0 + a1 * x + a2 * y + a3 * z + a4 * x * y + a5 * x * z + a6 * y * z + a7 * x * y * z;
  span.c[1] = a1 * dx + a2 * dy + a3 * dz + a4 * (x * dy + y * dx) + a5 * (x * dz + z * dx) +
              a6 * (y * dz + z * dy) + a7 * (x * y * dz + x * z * dy + y * z * dx);
  span.c[2] = a4 * dx * dy + a5 * dx * dz + a6 * dy * dz + a7 * (x * dy * dz + y * dx * dz + z * dx * dy);
  span.c[3] = a7 * dx * dy * dz;
  return true;
}

double cubic(const double c[4], double s) { return ((c[3] * s + c[2]) * s + c[1]) * s + c[0]; }

// The first root of the cubic in [0, length]: between consecutive extrema it is monotone, so
// the first piece whose ends differ in sign holds it; bisection finds it to double precision.
bool first_root(const double c[4], double length, double& root) {
  double breaks[4] = {0, length, length, length};
  int n = 1;
  // Extrema: 3 c3 s^2 + 2 c2 s + c1 = 0.
  const double qa = 3 * c[3], qb = 2 * c[2], qc = c[1];
  if (qa != 0) {
    const double disc = qb * qb - 4 * qa * qc;
    if (disc >= 0) {
      const double q = -0.5 * (qb + std::copysign(std::sqrt(disc), qb));
      double r0 = q / qa, r1 = q != 0 ? qc / q : r0;
      if (r0 > r1) std::swap(r0, r1);
      for (double r : {r0, r1})
        if (r > 0 && r < length) breaks[n++] = r;
    }
  } else if (qb != 0) {
    const double r = -qc / qb;
    if (r > 0 && r < length) breaks[n++] = r;
  }
  breaks[n++] = length;
  for (int k = 0; k + 1 < n; ++k) {
    double lo = breaks[k], hi = breaks[k + 1];
    double f_lo = cubic(c, lo);
    const double f_hi = cubic(c, hi);
    if (f_lo == 0) {
      root = lo;
      return true;
    }
    if (f_lo * f_hi > 0) continue;
    for (int it = 0; it < 100 && hi - lo > 1e-12 * std::max(1.0, hi); ++it) {
      const double mid = 0.5 * (lo + hi), f_mid = cubic(c, mid);
      if ((f_mid < 0) == (f_lo < 0) && f_mid != 0) {
        lo = mid;
        f_lo = f_mid;
      } else {
        hi = mid;
      }
    }
    root = 0.5 * (lo + hi);
    return true;
  }
  return false;
}

bool hit_in_voxel(const SdfGridData& g, int vx, int vy, int vz, const V3d& o, const V3d& d,
                  double t_max, double& t) {
  VoxelSpan span;
  if (!voxel_span(g, vx, vy, vz, o, d, t_max, span)) return false;
  double s = 0;
  if (!first_root(span.c, span.t_exit - span.t_enter, s)) return false;
  t = span.t_enter + s;
  return t > 0 && t < t_max;
}

void voxel_of_primitive(const SdfGridData& g, std::uint32_t primitive, int& vx, int& vy, int& vz) {
  const std::uint32_t rx = std::uint32_t(g.nx - 1), ry = std::uint32_t(g.ny - 1);
  vx = int(primitive % rx);
  vy = int(primitive / rx % ry);
  vz = int(primitive / (rx * ry));
}

void world_box_of(const SdfGrid& sdf, const V3d& lo_local, const V3d& hi_local, V3f& lo, V3f& hi) {
  lo = V3f(std::numeric_limits<float>::max());
  hi = V3f(-std::numeric_limits<float>::max());
  for (int corner = 0; corner < 8; ++corner) {
    const V3f p(float(corner & 1 ? hi_local.x : lo_local.x), float(corner & 2 ? hi_local.y : lo_local.y),
                float(corner & 4 ? hi_local.z : lo_local.z));
    const V3f w = transform_point(sdf.to_world, p);
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], w[a]);
      hi[a] = std::max(hi[a], w[a]);
    }
  }
}

}  // namespace

std::optional<SdfGridData> make_sdf_grid_data(int nx, int ny, int nz, std::vector<float> values) {
  SdfGridData g;
  g.nx = nx;
  g.ny = ny;
  g.nz = nz;
  g.values = std::move(values);
  for (int z = 0; z + 1 < nz; ++z)
    for (int y = 0; y + 1 < ny; ++y)
      for (int x = 0; x + 1 < nx; ++x) {
        bool all_positive = true, all_negative = true;
        for (int c = 0; c < 8; ++c) {
          const float v = g.at(x + (c & 1), y + (c >> 1 & 1), z + (c >> 2 & 1));
          all_positive &= v > 0;
          all_negative &= v < 0;
        }
        if (!all_positive && !all_negative)
          g.voxels.push_back(std::uint32_t(x + (nx - 1) * (y + (ny - 1) * z)));
      }
  if (g.voxels.empty()) return std::nullopt;
  return g;
}

std::optional<SdfGridData> read_sdf_grid_file(const std::string& path, std::string& error) {
  std::ifstream file(path, std::ios::binary);
  if (!file) {
    error = fmt::format("cannot open '{}'", path);
    return std::nullopt;
  }
  char magic[4] = {};
  std::int32_t header[5] = {};  // encoding, x, y, z resolution, channels
  float box[6];
  file.read(magic, 4);
  file.read(reinterpret_cast<char*>(header), sizeof(header));
  file.read(reinterpret_cast<char*>(box), sizeof(box));
  if (!file || std::memcmp(magic, "VOL", 3) != 0 || magic[3] != 3) {
    error = fmt::format("'{}' is not a grid volume file (VOL, version 3)", path);
    return std::nullopt;
  }
  const int nx = header[1], ny = header[2], nz = header[3];
  if (header[0] != 1 || header[4] != 1) {
    error = fmt::format("'{}': an SDF grid must be float32 (encoding 1) with one channel, not "
                        "encoding {} with {} channels", path, header[0], header[4]);
    return std::nullopt;
  }
  if (nx < 2 || ny < 2 || nz < 2 || double(nx) * ny * nz > 1 << 28) {
    error = fmt::format("'{}': resolution {} x {} x {} (each at least 2, at most 2^28 values)",
                        path, nx, ny, nz);
    return std::nullopt;
  }
  std::vector<float> values(std::size_t(nx) * ny * nz);
  file.read(reinterpret_cast<char*>(values.data()), std::streamsize(values.size() * sizeof(float)));
  if (!file) {
    error = fmt::format("'{}' ends before its {} x {} x {} values", path, nx, ny, nz);
    return std::nullopt;
  }
  for (float v : values)
    if (!std::isfinite(v)) {
      error = fmt::format("'{}' holds a value that is not finite", path);
      return std::nullopt;
    }
  std::optional<SdfGridData> grid = make_sdf_grid_data(nx, ny, nz, std::move(values));
  if (!grid) error = fmt::format("'{}': no voxel holds the surface (no sign change)", path);
  return grid;
}

double sdf_value(const SdfGridData& g, const V3d& p) {
  const V3d res = resolution(g);
  int i, j, k;
  double fx, fy, fz;
  axis_cell(p.x * res.x, g.nx, i, fx);
  axis_cell(p.y * res.y, g.ny, j, fy);
  axis_cell(p.z * res.z, g.nz, k, fz);
  auto lerp = [](double a, double b, double f) { return a + (b - a) * f; };
  const double c00 = lerp(g.at(i, j, k), g.at(i + 1, j, k), fx);
  const double c10 = lerp(g.at(i, j + 1, k), g.at(i + 1, j + 1, k), fx);
  const double c01 = lerp(g.at(i, j, k + 1), g.at(i + 1, j, k + 1), fx);
  const double c11 = lerp(g.at(i, j + 1, k + 1), g.at(i + 1, j + 1, k + 1), fx);
  return lerp(lerp(c00, c10, fy), lerp(c01, c11, fy), fz);
}

V3d sdf_voxel_gradient(const SdfGridData& g, const V3d& p, int vx, int vy, int vz) {
  const V3d size(1.0 / (g.nx - 1), 1.0 / (g.ny - 1), 1.0 / (g.nz - 1));
  const V3d corner(vx * size.x, vy * size.y, vz * size.z);
  return V3d((sdf_value(g, V3d(corner.x + size.x, p.y, p.z)) - sdf_value(g, V3d(corner.x, p.y, p.z))) / size.x,
             (sdf_value(g, V3d(p.x, corner.y + size.y, p.z)) - sdf_value(g, V3d(p.x, corner.y, p.z))) / size.y,
             (sdf_value(g, V3d(p.x, p.y, corner.z + size.z)) - sdf_value(g, V3d(p.x, p.y, corner.z))) / size.z);
}

V3d sdf_gradient(const SdfGridData& g, const V3d& p) {
  const V3d q = p * resolution(g);  // Imath: component-wise
  return sdf_voxel_gradient(g, p, int(q.x), int(q.y), int(q.z));
}

V3d sdf_smooth_normal(const SdfGridData& g, const V3d& p) {
  // The eight voxels around the sample nearest p; those with a negative index (off the grid)
  // take no part, and an axis with no valid voxel on one side leans wholly on the other.
  const V3d q = p * resolution(g);
  const int r[3] = {int(std::round(q.x)), int(std::round(q.y)), int(std::round(q.z))};
  std::array<V3d, 8> normals;
  std::array<bool, 8> valid;
  for (int c = 0; c < 8; ++c) {
    const int v[3] = {r[0] - 1 + (c & 1), r[1] - 1 + (c >> 1 & 1), r[2] - 1 + (c >> 2 & 1)};
    valid[c] = v[0] >= 0 && v[1] >= 0 && v[2] >= 0;
    normals[c] = V3d(0);
    if (!valid[c]) continue;
    const V3d n = sdf_voxel_gradient(g, p, v[0], v[1], v[2]);
    const double len = n.length();
    if (len > 0) normals[c] = n / len;
  }
  double w[3] = {q.x - r[0] + 0.5, q.y - r[1] + 0.5, q.z - r[2] + 0.5};
  for (int a = 0; a < 3; ++a) {
    bool low = false, high = false;  // some valid voxel at offset 0 / 1 along axis a
    for (int c = 0; c < 8; ++c)
      if (valid[c]) ((c >> a & 1) ? high : low) = true;
    if (!low) w[a] = 1;
    if (!high) w[a] = 0;
  }
  V3d n(0);
  for (int c = 0; c < 8; ++c) {
    const double weight = ((c & 1) ? w[0] : 1 - w[0]) * ((c >> 1 & 1) ? w[1] : 1 - w[1]) *
                          ((c >> 2 & 1) ? w[2] : 1 - w[2]);
    n += normals[c] * weight;
  }
  return n;
}

void sdf_voxel_bounds(const SdfGrid& sdf, std::uint32_t primitive, V3f& lo, V3f& hi) {
  const SdfGridData& g = *sdf.grid;
  int vx, vy, vz;
  voxel_of_primitive(g, sdf.grid->voxels[primitive], vx, vy, vz);
  const V3d res = resolution(g);
  world_box_of(sdf, V3d(vx / res.x, vy / res.y, vz / res.z),
               V3d((vx + 1) / res.x, (vy + 1) / res.y, (vz + 1) / res.z), lo, hi);
}

void sdf_grid_bounds(const SdfGrid& sdf, V3f& lo, V3f& hi) {
  world_box_of(sdf, V3d(0), V3d(1), lo, hi);
}

bool intersect_sdf_voxel(const SdfGrid& sdf, std::uint32_t primitive, const V3f& o, const V3f& d,
                         float t_max, float& t) {
  const SdfGridData& g = *sdf.grid;
  int vx, vy, vz;
  voxel_of_primitive(g, g.voxels[primitive], vx, vy, vz);
  const M44d to_object = to_double(sdf.to_object);
  V3d ol, dl;
  to_object.multVecMatrix(to_double(o), ol);
  to_object.multDirMatrix(to_double(d), dl);
  double hit = 0;
  if (!hit_in_voxel(g, vx, vy, vz, ol, dl, t_max, hit)) return false;
  t = float(hit);
  return t > 0 && t < t_max;
}

bool intersect_sdf_grid_reference(const SdfGrid& sdf, const V3f& o, const V3f& d, float t_max,
                                  float& t) {
  // Every voxel, the nearest hit kept: slow, but free of the voxel list and of Embree.
  const SdfGridData& g = *sdf.grid;
  const M44d to_object = to_double(sdf.to_object);
  V3d ol, dl;
  to_object.multVecMatrix(to_double(o), ol);
  to_object.multDirMatrix(to_double(d), dl);
  double best = t_max;
  bool found = false;
  for (int z = 0; z + 1 < g.nz; ++z)
    for (int y = 0; y + 1 < g.ny; ++y)
      for (int x = 0; x + 1 < g.nx; ++x) {
        double hit = 0;
        if (hit_in_voxel(g, x, y, z, ol, dl, best, hit)) {
          best = hit;
          found = true;
        }
      }
  if (found) t = float(best);
  return found;
}

SurfacePoint sdf_grid_surface(const SdfGrid& sdf, const V3f& near_point, bool flip) {
  SurfacePoint sp;
  sp.p = near_point;
  V3d local;
  to_double(sdf.to_object).multVecMatrix(to_double(near_point), local);
  // Normals to world by the inverse transpose: to_object's transpose on row vectors.
  const M44d normal_to_world = to_double(sdf.to_object).transposed();
  auto to_world_normal = [&](const V3d& n) {
    V3d w;
    normal_to_world.multDirMatrix(n, w);
    const double len = w.length();
    return len > 0 ? V3f(float(w.x / len), float(w.y / len), float(w.z / len)) : V3f(0);
  };
  const V3f ng = to_world_normal(sdf_gradient(*sdf.grid, local));
  sp.ng = ng.length() > 0 ? ng : V3f(0, 0, 1);
  const V3f ns = sdf.smooth_normals ? to_world_normal(sdf_smooth_normal(*sdf.grid, local)) : sp.ng;
  sp.ns = ns.length() > 0 ? ns : sp.ng;
  if (flip) {
    sp.ng = -sp.ng;
    sp.ns = -sp.ns;
  }
  // Blended normals can lean past the surface where the grid is coarse: keep ns on ng's side,
  // as mesh_surface does.
  if (dot(sp.ns, sp.ng) < 0) sp.ns = -sp.ns;
  sp.uv = V2f(0, 0);
  return sp;
}

}  // namespace darkroom
