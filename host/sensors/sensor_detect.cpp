// SPDX-License-Identifier: Apache-2.0
#include "host/sensors/sensor_detect.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>

namespace vkt::sensors {
namespace {

constexpr float kBinDeg = 0.05f;  // histogram bin; the closest beams of the table: 0.33 deg
constexpr float kLowDeg = -45.0f, kHighDeg = 45.0f;
constexpr int kPeakHalfWidth = 3;    // a peak is the largest bin within +-0.15 deg
constexpr float kMaxValley = 0.75f;  // of the peak, on both sides

// Elevation in degrees, or NaN for a point too near (or a no-return at the origin).
float elevation_deg(const io::Point& p) {
  float horizontal = std::hypot(p.x, p.y);
  if (std::hypot(horizontal, p.z) < kMinDetectRangeM) return std::nanf("");
  return std::atan2(p.z, horizontal) * (180.0f / std::numbers::pi_v<float>);
}

std::vector<float> beams_from_rings(std::span<const io::Point> points,
                                    std::span<const uint16_t> rings) {
  std::map<uint16_t, std::vector<float>> by_ring;
  for (size_t i = 0; i < points.size(); ++i) {
    float e = elevation_deg(points[i]);
    if (std::isfinite(e)) by_ring[rings[i]].push_back(e);
  }
  std::vector<float> beams;
  for (auto& [ring, e] : by_ring) {
    auto mid = e.begin() + std::ptrdiff_t(e.size() / 2);
    std::nth_element(e.begin(), mid, e.end());
    beams.push_back(*mid);
  }
  std::sort(beams.begin(), beams.end());
  return beams;
}

std::vector<float> smoothed_histogram(std::span<const io::Point> points) {
  const int bins = int((kHighDeg - kLowDeg) / kBinDeg);
  std::vector<float> h(size_t(bins), 0.0f);
  for (const io::Point& p : points) {
    float e = elevation_deg(p);
    if (!(e >= kLowDeg && e < kHighDeg)) continue;
    h[size_t((e - kLowDeg) / kBinDeg)] += 1.0f;
  }
  std::vector<float> s(h.size(), 0.0f);  // [1 2 1] / 4: a beam's spread over two bins is one peak
  for (size_t i = 1; i + 1 < h.size(); ++i)
    s[i] = 0.25f * h[i - 1] + 0.5f * h[i] + 0.25f * h[i + 1];
  return s;
}

bool is_peak(const std::vector<float>& s, int i, float floor) {
  if (s[size_t(i)] < floor) return false;
  for (int k = -kPeakHalfWidth; k <= kPeakHalfWidth; ++k) {
    int j = i + k;
    if (k == 0 || j < 0 || j >= int(s.size())) continue;
    // Ties go to the lower bin, so a flat top gives one peak.
    if (s[size_t(j)] > s[size_t(i)] || (k < 0 && s[size_t(j)] == s[size_t(i)])) return false;
  }
  return true;
}

// The lowest bin strictly between bins a and b.
float valley(const std::vector<float>& s, int a, int b) {
  float v = s[size_t(a)];
  for (int i = a + 1; i < b; ++i) v = std::min(v, s[size_t(i)]);
  return v;
}

std::vector<float> beams_from_histogram(std::span<const io::Point> points) {
  std::vector<float> s = smoothed_histogram(points);
  // A beam must hold a few points and 2 % of the fullest beam's: stray returns between the
  // beams (mixed pixels, multi-path) make small bumps, not beams.
  float top = *std::max_element(s.begin(), s.end());
  float floor = std::max(3.0f, 0.02f * top);
  std::vector<int> peaks;
  for (int i = 0; i < int(s.size()); ++i)
    if (is_peak(s, i, floor)) peaks.push_back(i);
  // ... and stand out of the valleys on both sides (a beam's neighbours are gaps; elevations
  // spread evenly, as from a cloud that is no spinning lidar's, give bumps of noise).
  std::vector<float> beams;
  for (size_t k = 0; k < peaks.size(); ++k) {
    float left = k > 0 ? valley(s, peaks[k - 1], peaks[k]) : 0.0f;
    float right = k + 1 < peaks.size() ? valley(s, peaks[k], peaks[k + 1]) : 0.0f;
    if (std::max(left, right) <= kMaxValley * s[size_t(peaks[k])])
      beams.push_back(kLowDeg + (float(peaks[k]) + 0.5f) * kBinDeg);
  }
  return beams;
}

}  // namespace

double match_distance(const std::vector<float>& beams_deg, const SensorSpec& sensor) {
  if (beams_deg.empty()) return 1e9;
  const float lo = beams_deg.front(), hi = beams_deg.back();
  int inside = 0;  // the sensor's beams inside the observed span
  for (float e : sensor.elevations_deg) inside += e >= lo - 0.3f && e <= hi + 0.3f;
  double count_error = std::abs(double(beams_deg.size()) - inside) / std::max(inside, 1);
  double outside_deg = std::max(0.0f, sensor.elevation_min_deg() - lo - 0.5f) +
                       std::max(0.0f, hi - sensor.elevation_max_deg() - 0.5f);
  double unseen = 1.0 - double(inside) / double(sensor.beams());  // beams that saw nothing
  return count_error + outside_deg + 0.3 * unseen;
}

SensorDetection detect_sensor(std::span<const io::Point> points, std::span<const uint16_t> rings) {
  SensorDetection d;
  const bool have_rings = !rings.empty() && rings.size() == points.size();
  d.method = have_rings ? "ring field" : "elevation histogram";
  d.beams_deg = have_rings ? beams_from_rings(points, rings) : beams_from_histogram(points);
  if (d.beams_deg.empty()) return d;
  d.match_distance = 1e9;
  for (const SensorSpec& s : sensor_table()) {
    double m = match_distance(d.beams_deg, s);
    if (m < d.match_distance) d.match_distance = m, d.closest = &s;  // ties: the first listed
  }
  d.matched = d.match_distance < kMaxMatchDistance;
  return d;
}

}  // namespace vkt::sensors
