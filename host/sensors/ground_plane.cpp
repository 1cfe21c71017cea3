// SPDX-License-Identifier: Apache-2.0
#include "host/sensors/ground_plane.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

namespace vkt::sensors {
namespace {

constexpr double kTukey = 4.685;
constexpr size_t kMinBins = 10;

struct Low {
  double x, y, z;
  int ring;
};

// The estimate's working arrays, kept per thread and reused scan after scan, so that a stream
// (a classifier's every scan, a ROS node's every message) allocates nothing here once warm;
// the values and their order are those of fresh arrays, so the plane is the same to the bit.
struct Scratch {
  std::vector<Low> low;
  std::vector<double> z, w, r;
  std::vector<io::Point> near;
};

Scratch& scratch() {
  thread_local Scratch s;
  return s;
}

// The lowest point of every polar bin that holds one, into `low`.
void lowest_per_bin(std::span<const io::Point> points, const GroundPlaneOptions& o,
                    std::vector<Low>& low) {
  const int rings = std::max(1, int(std::ceil((o.max_range_m - o.min_range_m) / o.ring_m)));
  const size_t bins = size_t(rings) * size_t(o.sectors);
  low.assign(bins, {0, 0, std::numeric_limits<double>::infinity(), 0});
  const float to_sector = float(o.sectors) / (2 * std::numbers::pi_v<float>);
  // A cheap test on r^2 first, with a margin, so that the sqrt below decides as before.
  const float lo2 = 0.99f * o.min_range_m * o.min_range_m,
              hi2 = 1.01f * o.max_range_m * o.max_range_m;
  const size_t stride = size_t(std::max(1, o.stride));
  for (size_t i = 0; i < points.size(); i += stride) {
    const io::Point& p = points[i];
    const float r2 = p.x * p.x + p.y * p.y;
    if (!(r2 >= lo2 && r2 < hi2)) continue;
    float r = std::sqrt(r2);
    if (!(r >= o.min_range_m && r < o.max_range_m) || !std::isfinite(p.z)) continue;
    int ring = std::min(rings - 1, int((r - o.min_range_m) / o.ring_m));
    int sector = std::clamp(int((std::atan2(p.y, p.x) + std::numbers::pi_v<float>)*to_sector), 0,
                            o.sectors - 1);
    Low& l = low[size_t(ring) * size_t(o.sectors) + size_t(sector)];
    if (p.z < l.z) l = {p.x, p.y, p.z, ring};
  }
  std::erase_if(low, [](const Low& l) { return !std::isfinite(l.z); });
}

struct Plane {
  double a = 0, b = 0, c = 0;  // z = a x + b y + c
  double at(const Low& l) const { return l.z - (a * l.x + b * l.y + c); }
};

// The normal equations of the weighted least squares of z = a x + b y + c, summed point by
// point (no copy of the points), solved by Cramer's rule.
struct NormalEquations {
  double s[3][3] = {}, t[3] = {};
  size_t n = 0;

  void add(double x, double y, double z, double w) {
    const double v[3] = {x, y, 1.0};
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) s[r][c] += w * v[r] * v[c];
      t[r] += w * v[r] * z;
    }
    ++n;
  }
  // False when the points do not fix a plane.
  bool solve(Plane& out) const {
    auto det = [](const double m[3][3]) {
      return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
             m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
             m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    };
    const double d = det(s);
    if (!(std::abs(d) > 1e-9)) return false;
    double k[3];
    for (int col = 0; col < 3; ++col) {
      double m[3][3];
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) m[r][c] = c == col ? t[r] : s[r][c];
      k[col] = det(m) / d;
    }
    out = {k[0], k[1], k[2]};
    return true;
  }
};

bool fit(const std::vector<Low>& p, const std::vector<double>& w, Plane& out) {
  NormalEquations e;
  for (size_t i = 0; i < p.size(); ++i) e.add(p[i].x, p[i].y, p[i].z, w[i]);
  return e.solve(out);
}

// The median of v, reordering v.
double median_in_place(std::vector<double>& v) {
  auto mid = v.begin() + std::ptrdiff_t(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

// Robust sigma of the residuals (1.4826 x the median absolute residual).
double robust_sigma(const std::vector<Low>& p, const Plane& plane, std::vector<double>& r) {
  r.resize(p.size());
  for (size_t i = 0; i < p.size(); ++i) r[i] = std::abs(plane.at(p[i]));
  return 1.4826 * median_in_place(r);
}

// The lowest point of a bin lies below the ground by its noise (about 2 sigma of the range
// noise): the plane is refitted to every point near it (within kBand, biweight), near the sensor.
constexpr double kBand = 0.08;
constexpr float kRefineRangeM = 8.0f;

Plane refine(std::span<const io::Point> points, Plane plane, const GroundPlaneOptions& o,
             std::vector<io::Point>& near) {
  const float near2 = kRefineRangeM * kRefineRangeM, min2 = o.min_range_m * o.min_range_m;
  // The near points once (every stride-th), in scan order, for both passes.
  near.clear();
  const size_t stride = size_t(std::max(1, o.stride));
  for (size_t i = 0; i < points.size(); i += stride) {
    const io::Point& p = points[i];
    const float r2 = p.x * p.x + p.y * p.y;
    if (r2 >= min2 && r2 < near2) near.push_back(p);
  }
  for (int pass = 0; pass < 2; ++pass) {
    NormalEquations e;
    for (const io::Point& p : near) {
      double u = (p.z - (plane.a * p.x + plane.b * p.y + plane.c)) / kBand;
      if (std::abs(u) < 1) e.add(p.x, p.y, p.z, (1 - u * u) * (1 - u * u));
    }
    if (e.n < 3 * kMinBins || !e.solve(plane)) break;
  }
  return plane;
}

GroundPlane from_plane(const Plane& q, size_t bins, size_t support, double sigma) {
  const double norm = std::sqrt(1.0 + q.a * q.a + q.b * q.b), deg = 180.0 / std::numbers::pi;
  GroundPlane g;
  g.found = true;
  g.height_m = -q.c / norm;
  g.pitch_deg = std::asin(q.a / norm) * deg;
  g.roll_deg = std::atan2(-q.b, 1.0) * deg;
  g.bins = bins;
  g.support = support;
  g.residual_m = sigma;
  return g;
}

}  // namespace

GroundPlane estimate_ground_plane(std::span<const io::Point> points, const GroundPlaneOptions& o) {
  GroundPlane none;
  none.height_m = none.roll_deg = none.pitch_deg = std::numeric_limits<double>::quiet_NaN();
  Scratch& s = scratch();
  std::vector<Low>& low = s.low;
  lowest_per_bin(points, o, low);
  none.bins = low.size();
  if (low.size() < kMinBins) return none;
  // The start: the level plane at the median of the nearest bins (2-6 m), the ground the
  // vehicle stands on, so that a field below a road's ditches or a slope beside it cannot win.
  std::vector<double>&z = s.z, &w = s.w;
  z.clear();
  w.assign(low.size(), 1.0);
  for (const Low& l : low)
    if (l.ring < 2) z.push_back(l.z);
  if (z.size() < 4)
    for (const Low& l : low) z.push_back(l.z);
  Plane plane{0, 0, median_in_place(z)};
  double sigma = 0;
  for (int iteration = 0; iteration < 12; ++iteration) {
    sigma = std::max(robust_sigma(low, plane, s.r), iteration < 4 ? 0.10 : 0.03);
    for (size_t i = 0; i < low.size(); ++i) {
      double u = plane.at(low[i]) / (kTukey * sigma);
      // Nearer bins count more: the plane sought is the one under the sensor.
      double near = 1.0 / (1.0 + low[i].ring * 0.5);
      w[i] = std::abs(u) < 1 ? near * (1 - u * u) * (1 - u * u) : 0.0;
    }
    if (!fit(low, w, plane)) return none;
  }
  size_t support = size_t(std::count_if(w.begin(), w.end(), [](double v) { return v > 0; }));
  if (support < kMinBins) return none;
  return from_plane(refine(points, plane, o, s.near), low.size(), support, sigma);
}

}  // namespace vkt::sensors
