#version 450
// Cell features 0..4 (count, mean_height, height_std, height_range, height_disturbance) of one
// cell per invocation from its binned points; the same float operations as features_of_cell
// in host/grid/cell_features.cpp (definitions in host/grid/cell_features.h). Also, for the
// neighbourhood pass (cell_features_step), the cell's (min z, mean, max z, 0). Empty cells
// are skipped: the host fills the features with 0 and the extents with +inf beforehand.
// Features 5 and 6 are left to cell_features_step.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

const uint F = 7;
struct Point { float x, y, z, intensity; };
layout(std430, binding = 0) readonly buffer Sorted { Point pts[]; };
layout(std430, binding = 1) readonly buffer Offsets { uint offsets[]; };
layout(std430, binding = 2) writeonly buffer Features { float features[]; };
layout(std430, binding = 3) writeonly buffer Extent { vec4 ext[]; };
layout(push_constant) uniform Push {
  uint cells_per_side;
  float half_extent;
  float cell_m;
  float ridge;
} pc;

void main() {
  // 2-D dispatch (x = column, y = row): no integer division, which llvmpipe scalarises.
  uint col = gl_GlobalInvocationID.x, row = gl_GlobalInvocationID.y;
  uint n_side = pc.cells_per_side;
  if (col >= n_side || row >= n_side) return;
  uint cell = row * n_side + col;
  uint first = offsets[cell], last = offsets[cell + 1];
  uint base = cell * F;
  uint n = last - first;
  if (n == 0) return;
  precise float cx = pc.half_extent - (float(row) + 0.5) * pc.cell_m;
  precise float cy = pc.half_extent - (float(col) + 0.5) * pc.cell_m;
  float zref = pts[first].z;
  float zmin = zref, zmax = zref;
  precise float sx = 0.0, sy = 0.0, sz = 0.0;
  for (uint i = first; i < last; ++i) {
    Point p = pts[i];
    zmin = min(zmin, p.z);
    zmax = max(zmax, p.z);
    sx += p.x - cx;
    sy += p.y - cy;
    sz += p.z - zref;
  }
  float inv_n = 1.0 / float(n);
  precise float mx = sx * inv_n, my = sy * inv_n, mz = sz * inv_n;
  precise float szz = 0.0, sxx = 0.0, sxy = 0.0, syy = 0.0, sxz = 0.0, syz = 0.0;
  for (uint i = first; i < last; ++i) {
    Point p = pts[i];
    precise float dz = (p.z - zref) - mz, dx = (p.x - cx) - mx, dy = (p.y - cy) - my;
    szz += dz * dz;
    sxx += dx * dx;
    sxy += dx * dy;
    syy += dy * dy;
    sxz += dx * dz;
    syz += dy * dz;
  }
  precise float lambda = float(n) * pc.ridge;
  precise float A = sxx + lambda, C = syy + lambda;
  precise float det = A * C - sxy * sxy;
  precise float a = (C * sxz - sxy * syz) / det, b = (A * syz - sxy * sxz) / det;
  precise float fit = a * (a * sxx + b * sxy) + b * (a * sxy + b * syy);
  precise float ssr = max(0.0, szz - 2.0 * (a * sxz + b * syz) + fit);
  precise float mean = zref + mz;
  features[base + 0] = float(n);
  features[base + 1] = mean;
  features[base + 2] = sqrt(szz * inv_n);
  features[base + 3] = zmax - zmin;
  features[base + 4] = sqrt(ssr * inv_n);
  ext[cell] = vec4(zmin, mean, zmax, 0.0);
}
