// SPDX-License-Identifier: Apache-2.0
#include "host/sim/striper_sim.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <mutex>
#include <nlohmann/json.hpp>
#include <numbers>
#include <stdexcept>
#include <thread>

#include "host/common/random.h"
#include "host/common/units.h"
#include "host/io/npy.h"

namespace vkt::sim {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// xoshiro256** and double Box-Muller (host/common/random.h), so that a seed gives the same
// images on every standard library.
class Rng : public Random<Xoshiro256ss> {
 public:
  using Random::Random;
  // Cheap near-Gaussian noise (Irwin-Hall of four 16-bit uniforms, rescaled to unit variance)
  // for the per-pixel terms, where Box-Muller's log and cos dominated the rendering time.
  double noise() {
    uint64_t r = next();
    double s = double(r & 0xffff) + double((r >> 16) & 0xffff) + double((r >> 32) & 0xffff) +
               double(r >> 48);
    return (s / 65536.0 - 2.0) * 1.7320508075688772;
  }
};

uint64_t mix_seed(uint64_t a, uint64_t b) {
  return splitmix64_mix(a * kGoldenGamma + b + 0x632be59bd9b4e019ull);
}

// ---- height profiles along the line (lateral spacing kProfileStep) ------------------------

constexpr double kProfileStep = 0.25e-3;  // m
constexpr double kProfileHalf = 0.30;     // m each side of the centre (wider than the view)

void add_ar1(std::vector<double>& h, Rng& rng, double corr_m, double sigma_m) {
  double a = std::exp(-kProfileStep / corr_m), b = std::sqrt(1.0 - a * a) * sigma_m;
  double x = rng.normal() * sigma_m;
  for (double& v : h) {
    x = a * x + b * rng.normal();
    v += x;
  }
}

void add_sinusoids(std::vector<double>& h, Rng& rng, int count, double min_wave, double max_wave,
                   double amplitude) {
  for (int k = 0; k < count; ++k) {
    double wave = rng.uniform(min_wave, max_wave), phase = rng.uniform(0, 2 * std::numbers::pi);
    double a = amplitude * rng.uniform(0.5, 1.0);
    for (size_t i = 0; i < h.size(); ++i)
      h[i] += a * std::sin(2 * std::numbers::pi * double(i) * kProfileStep / wave + phase);
  }
}

// Stones seen side-on: the profile is the upper envelope of half-ellipses.
void add_stones(std::vector<double>& h, Rng& rng, double spacing_m, double rmin, double rmax) {
  std::vector<double> top(h.size(), 0.0);
  double length = double(h.size()) * kProfileStep;
  for (double c = rng.exponential(spacing_m); c < length; c += rng.exponential(spacing_m)) {
    double r = rng.uniform(rmin, rmax), k = rng.uniform(0.4, 0.9);
    long i0 = std::max(0L, long((c - r) / kProfileStep)),
         i1 = std::min(long(h.size()) - 1, long((c + r) / kProfileStep));
    for (long i = i0; i <= i1; ++i) {
      double d = double(i) * kProfileStep - c;
      if (std::abs(d) < r) top[i] = std::max(top[i], k * std::sqrt(r * r - d * d));
    }
  }
  for (size_t i = 0; i < h.size(); ++i) h[i] += top[i];
}

// Per-terrain roughness (002 Fig. 3: asphalt flattest; sand low-frequency undulations, at times
// as flat as asphalt, at times coarse; grass and gravel rich in high frequencies and variable).
std::vector<double> height_profile(const StriperImageSpec& s, Rng& rng) {
  std::vector<double> h(size_t(2 * kProfileHalf / kProfileStep) + 1, 0.0);
  double spread = s.indoor ? 0.15 : 0.4;  // indoor patches are more homogeneous
  auto vary = [&] { return rng.uniform(1.0 - spread, 1.0 + spread); };
  switch (s.terrain) {
    case StriperTerrain::Asphalt:
      add_ar1(h, rng, 1.5e-3, 0.35e-3 * vary());
      add_ar1(h, rng, 20e-3, 0.3e-3 * vary());
      if (!s.indoor && rng.uniform() < 0.3)
        add_stones(h, rng, 6e-3, 1.0e-3, 2.5e-3);  // worn, open aggregate
      break;
    case StriperTerrain::Grass:
      if (!s.indoor && rng.uniform() < 0.3) {  // mown or sparse grass
        add_ar1(h, rng, 1.0e-3, 2.0e-3 * vary());
        add_ar1(h, rng, 15e-3, 1.5e-3 * vary());
      } else {
        add_ar1(h, rng, 1.0e-3, 5.0e-3 * vary());
        add_ar1(h, rng, 15e-3, 4.0e-3 * vary());
      }
      break;
    case StriperTerrain::Gravel:
      if (!s.indoor && rng.uniform() < 0.3)
        add_stones(h, rng, 4e-3, 1.5e-3, 4e-3);  // fine gravel
      else
        add_stones(h, rng, 9e-3 * vary(), 3e-3, 10e-3);
      add_ar1(h, rng, 0.5e-3, 0.2e-3);
      if (!s.indoor && rng.uniform() < 0.25) add_ar1(h, rng, 1.0e-3, 2.0e-3);  // grass among gravel
      break;
    case StriperTerrain::Sand: {
      double amplitude = s.indoor ? rng.uniform(1.0e-3, 2.0e-3) : rng.uniform(0.2e-3, 4.0e-3);
      add_sinusoids(h, rng, 3, 40e-3, 250e-3, amplitude);
      add_ar1(h, rng, 0.5e-3, 0.12e-3 * vary());
      if (rng.uniform() < 0.2) add_ar1(h, rng, 3e-3, 0.8e-3);  // footprints, coarse patches
      break;
    }
  }
  // Tilt and offset of the ground under the robot (002 removes them by detrending).
  double slope = rng.uniform(-0.05, 0.05), offset = rng.uniform(-8e-3, 8e-3);
  for (size_t i = 0; i < h.size(); ++i)
    h[i] += offset + slope * (double(i) * kProfileStep - kProfileHalf);
  return h;
}

// ---- surface albedo (what the GLCM sees) ----------------------------------------------------

class Albedo {
 public:
  Albedo(int w, int h) : w_(w), h_(h), a_(size_t(w) * h) {}
  float& at(int u, int v) { return a_[size_t(v) * w_ + u]; }
  int w() const { return w_; }
  int h() const { return h_; }
  std::vector<float>& data() { return a_; }

  // Smooth value noise with cells of `cell` pixels, amplitude `amp` (bilinear).
  void add_value_noise(Rng& rng, double cell, double amp) {
    int gw = int(w_ / cell) + 3, gh = int(h_ / cell) + 3;
    std::vector<float> g(size_t(gw) * gh);
    for (auto& x : g) x = float(rng.uniform(-1, 1));
    for (int v = 0; v < h_; ++v) {
      double fy = v / cell;
      int iy = int(fy);
      double ty = fy - iy;
      for (int u = 0; u < w_; ++u) {
        double fx = u / cell;
        int ix = int(fx);
        double tx = fx - ix;
        auto G = [&](int x, int y) { return double(g[size_t(y) * gw + x]); };
        double top = G(ix, iy) * (1 - tx) + G(ix + 1, iy) * tx;
        double bot = G(ix, iy + 1) * (1 - tx) + G(ix + 1, iy + 1) * tx;
        at(u, v) += float(amp * (top * (1 - ty) + bot * ty));
      }
    }
  }
  void add_white(Rng& rng, double amp) {
    for (auto& x : a_) x += float(amp * rng.noise());
  }
  void fill(float value) { std::fill(a_.begin(), a_.end(), value); }
  void disc(double cu, double cv, double r, float value) {
    for (int v = std::max(0, int(cv - r)); v <= std::min(h_ - 1, int(cv + r)); ++v)
      for (int u = std::max(0, int(cu - r)); u <= std::min(w_ - 1, int(cu + r)); ++u)
        if ((u - cu) * (u - cu) + (v - cv) * (v - cv) <= r * r) at(u, v) = value;
  }
  // A grass blade: a segment of half-width `hw` that brightens towards its middle.
  void blade(double u0, double v0, double angle, double len, double hw, float value) {
    double du = std::cos(angle), dv = std::sin(angle);
    double u1 = u0 + du * len, v1 = v0 + dv * len;
    int umin = std::max(0, int(std::min(u0, u1) - hw - 1)),
        umax = std::min(w_ - 1, int(std::max(u0, u1) + hw + 1));
    int vmin = std::max(0, int(std::min(v0, v1) - hw - 1)),
        vmax = std::min(h_ - 1, int(std::max(v0, v1) + hw + 1));
    for (int v = vmin; v <= vmax; ++v)
      for (int u = umin; u <= umax; ++u) {
        double t = (u - u0) * du + (v - v0) * dv;
        if (t < 0 || t > len) continue;
        double d = std::abs(-(u - u0) * dv + (v - v0) * du);
        if (d <= hw) at(u, v) = value * float(1.0 - 0.35 * d / hw);
      }
  }

 private:
  int w_, h_;
  std::vector<float> a_;
};

void gravel_albedo(Albedo& a, Rng& rng) {
  const double cell = rng.uniform(7, 26);  // fine gravel comes close to asphalt's aggregate
  int gw = int(a.w() / cell) + 2, gh = int(a.h() / cell) + 2;
  struct Stone {
    double u, v;
    float albedo;
  };
  std::vector<Stone> stones(size_t(gw) * gh);
  for (int j = 0; j < gh; ++j)
    for (int i = 0; i < gw; ++i)
      stones[size_t(j) * gw + i] = {(i + rng.uniform()) * cell, (j + rng.uniform()) * cell,
                                    float(rng.uniform(0.2, 0.7))};
  for (int v = 0; v < a.h(); ++v)
    for (int u = 0; u < a.w(); ++u) {
      int ci = int(u / cell), cj = int(v / cell);
      double d1 = 1e30, d2 = 1e30;
      float alb = 0;
      for (int j = std::max(0, cj - 1); j <= std::min(gh - 1, cj + 1); ++j)
        for (int i = std::max(0, ci - 1); i <= std::min(gw - 1, ci + 1); ++i) {
          const Stone& s = stones[size_t(j) * gw + i];
          double d = (u - s.u) * (u - s.u) + (v - s.v) * (v - s.v);  // squared
          if (d < d1) {
            d2 = d1;
            d1 = d;
            alb = s.albedo;
          } else if (d < d2) {
            d2 = d;
          }
        }
      d1 = std::sqrt(d1);
      d2 = std::sqrt(d2);
      double edge = std::min(1.0, (d2 - d1) / 3.0);  // dark gaps between stones
      double shade = 1.0 - 0.25 * std::min(1.0, d1 / cell);
      a.at(u, v) = float(alb * (0.35 + 0.65 * edge) * shade);
    }
  a.add_white(rng, 0.04);
}

Albedo surface_albedo(const StriperImageSpec& s, int w, int h, Rng& rng) {
  Albedo a(w, h);
  switch (s.terrain) {
    case StriperTerrain::Asphalt: {
      a.fill(float(rng.uniform(0.22, 0.40)));
      a.add_value_noise(rng, rng.uniform(2.5, 5.0), 0.08);
      a.add_white(rng, 0.06);
      int specks = int(rng.uniform(400, 3000));
      for (int k = 0; k < specks; ++k)
        a.disc(rng.uniform(0, w), rng.uniform(0, h), rng.uniform(0.8, 2.2),
               float(rng.uniform(0.45, 0.65)));
      break;
    }
    case StriperTerrain::Grass: {
      a.fill(0.15f);
      a.add_value_noise(rng, 8.0, 0.05);
      int blades = int(rng.uniform(150, 450));
      for (int k = 0; k < blades; ++k) {
        double angle =
            std::numbers::pi / 2 + 0.45 * rng.normal();  // mostly along the image columns
        a.blade(rng.uniform(-40, w), rng.uniform(-80, h), angle, rng.uniform(30, 140),
                rng.uniform(0.8, 1.8),
                float(rng.uniform(0.55, 0.95)));  // chlorophyll is bright in the near infrared
      }
      a.add_white(rng, 0.03);
      break;
    }
    case StriperTerrain::Gravel: {
      gravel_albedo(a, rng);
      if (!s.indoor && rng.uniform() < 0.3) {  // outdoor gravel is seldom pure (002 Sec. 3.3.6)
        int blades = int(rng.uniform(20, 80));
        for (int k = 0; k < blades; ++k)
          a.blade(rng.uniform(0, w), rng.uniform(0, h), std::numbers::pi / 2 + 0.5 * rng.normal(),
                  rng.uniform(30, 100), rng.uniform(0.8, 1.5), float(rng.uniform(0.55, 0.9)));
      }
      break;
    }
    case StriperTerrain::Sand: {
      a.fill(s.red_sand ? float(rng.uniform(0.44, 0.50)) : float(rng.uniform(0.58, 0.66)));
      a.add_value_noise(rng, 24.0, 0.05);
      a.add_value_noise(rng, 2.0, 0.03);
      a.add_white(rng, s.red_sand ? 0.045 : 0.035);
      break;
    }
  }
  return a;
}

struct LaserLook {
  double peak, sigma_px, halo, halo_px, dropout_rate;
};

LaserLook laser_look(const StriperImageSpec& s) {
  switch (s.terrain) {
    case StriperTerrain::Asphalt: return {330, 1.1, 0.10, 12, 0.002};
    case StriperTerrain::Grass: return {260, 2.2, 0.20, 20, 0.03};
    case StriperTerrain::Gravel: return {300, 1.4, 0.12, 14, 0.008};
    case StriperTerrain::Sand: return {260, 1.6, 0.25, 22, 0.002};
  }
  return {300, 1.5, 0.1, 15, 0.0};
}

// Column-wise true line row and height from the profile, by projecting the profile's points and
// interpolating between the two that bracket each column.
void trace_line(const StriperGeometry& g, const std::vector<double>& h, StriperImage& img) {
  const int w = g.width;
  img.line_row.assign(w, kNaN);
  img.height_m.assign(w, kNaN);
  std::vector<glm::dvec3> uv(h.size());
  for (size_t i = 0; i < h.size(); ++i) {
    double lateral = double(i) * kProfileStep - kProfileHalf;
    uv[i] = g.project(g.plane_to_world(lateral, h[i]));
  }
  // Lateral increases to the left, so u decreases along the profile.
  for (size_t i = 0; i + 1 < uv.size(); ++i) {
    double ua = uv[i].x, ub = uv[i + 1].x;
    double hi = std::max(ua, ub), lo = std::min(ua, ub);
    for (int u = std::max(0, int(std::ceil(lo))); u <= std::min(w - 1, int(std::floor(hi))); ++u) {
      if (!std::isnan(img.line_row[u]) || hi == lo) continue;  // keep the first crossing
      double t = (double(u) - ua) / (ub - ua);
      img.line_row[u] = float(uv[i].y + t * (uv[i + 1].y - uv[i].y));
      img.height_m[u] = float(h[i] + t * (h[i + 1] - h[i]));
    }
  }
}

void drop_columns(StriperImage& img, double rate, Rng& rng) {
  const int w = int(img.line_row.size());
  for (int u = 0; u < w; ++u) {
    if (rng.uniform() >= rate) continue;
    int run = 1 + int(rng.uniform() * 8);
    for (int k = u; k < std::min(w, u + run); ++k) img.line_row[k] = img.height_m[k] = kNaN;
    u += run;
  }
}

}  // namespace

const char* striper_terrain_name(StriperTerrain t) {
  switch (t) {
    case StriperTerrain::Asphalt: return "asphalt";
    case StriperTerrain::Grass: return "grass";
    case StriperTerrain::Gravel: return "gravel";
    case StriperTerrain::Sand: return "sand";
  }
  return "?";
}

glm::dvec3 StriperGeometry::camera_position() const {
  double line_x = laser_height_m / std::tan(laser_pitch_deg * kDeg);
  double axis_reach = camera_height_m / std::tan(camera_pitch_deg * kDeg);
  return {line_x - axis_reach, 0.0, camera_height_m};
}

double StriperGeometry::focal_px() const {
  double distance = camera_height_m / std::sin(camera_pitch_deg * kDeg);
  return 0.5 * width * distance / (0.5 * patch_width_m);
}

// Camera axes: z forward and down by the pitch, x to the right (-Y), y down in the image.
static void camera_axes(const StriperGeometry& g, glm::dvec3& x, glm::dvec3& y, glm::dvec3& z) {
  double b = g.camera_pitch_deg * kDeg;
  z = {std::cos(b), 0.0, -std::sin(b)};
  x = {0.0, -1.0, 0.0};
  y = glm::cross(z, x);
}

glm::dvec3 StriperGeometry::project(const glm::dvec3& world) const {
  glm::dvec3 ax, ay, az;
  camera_axes(*this, ax, ay, az);
  glm::dvec3 p = world - camera_position();
  double xc = glm::dot(p, ax), yc = glm::dot(p, ay), zc = glm::dot(p, az);
  double f = focal_px();
  return {f * xc / zc + 0.5 * (width - 1), f * yc / zc + 0.5 * (height - 1), zc};
}

glm::dvec3 StriperGeometry::plane_to_world(double x, double y) const {
  return {(laser_height_m - y) / std::tan(laser_pitch_deg * kDeg), x, y};
}

glm::dmat3 StriperGeometry::homography() const {
  // Plane point P(x, y) = P0 + x e1 + y e2; image ~ K R (P - C) = M [x y 1]^T; H = M^-1.
  glm::dvec3 ax, ay, az;
  camera_axes(*this, ax, ay, az);
  glm::dvec3 p0 = plane_to_world(0, 0) - camera_position();
  glm::dvec3 e1 = plane_to_world(1, 0) - plane_to_world(0, 0),
             e2 = plane_to_world(0, 1) - plane_to_world(0, 0);
  double f = focal_px(), cx = 0.5 * (width - 1), cy = 0.5 * (height - 1);
  auto image_of = [&](const glm::dvec3& d) {  // K R d
    double xc = glm::dot(d, ax), yc = glm::dot(d, ay), zc = glm::dot(d, az);
    return glm::dvec3(f * xc + cx * zc, f * yc + cy * zc, zc);
  };
  glm::dmat3 m(image_of(e1), image_of(e2), image_of(p0));  // columns
  glm::dmat3 hm = glm::inverse(m);
  return hm / hm[2][2];
}

StriperImage render_striper_image(const StriperGeometry& g, const StriperImageSpec& spec) {
  Rng rng(spec.seed);
  StriperImage img;
  img.image.width = g.width;
  img.image.height = g.height;
  img.image.pixels.assign(size_t(g.width) * g.height, 0);

  std::vector<double> h = height_profile(spec, rng);
  trace_line(g, h, img);
  LaserLook look = laser_look(spec);
  drop_columns(img, look.dropout_rate, rng);
  if (spec.laser_off) {
    std::fill(img.line_row.begin(), img.line_row.end(), kNaN);
    std::fill(img.height_m.begin(), img.height_m.end(), kNaN);
  }
  Albedo albedo = surface_albedo(spec, g.width, g.height, rng);

  // Speckle: a slowly varying gain along the line.
  std::vector<double> gain(g.width);
  double s = 0;
  for (int u = 0; u < g.width; ++u) {
    s = 0.9 * s + 0.1 * rng.normal();
    gain[u] = std::exp(0.5 * s);
  }
  double ambient = std::min(25.0, 10.0 * spec.lux / 653.0);
  for (int v = 0; v < g.height; ++v) {
    for (int u = 0; u < g.width; ++u) {
      double a = std::clamp(double(albedo.at(u, v)), 0.0, 1.0);
      double value = 3.0 + ambient * a + 1.5 * rng.noise();
      float row = img.line_row[u];
      double d = std::isnan(row) ? 1e9 : v - double(row), ad = std::abs(d);
      if (ad < 8 * look.halo_px) {  // beyond, the band is below a hundredth of a grey level
        double band = look.halo * std::exp(-ad / look.halo_px);
        if (ad < 8 * look.sigma_px) band += std::exp(-d * d / (2 * look.sigma_px * look.sigma_px));
        value += look.peak * gain[u] * band * (0.3 + 0.7 * a);
      }
      img.image.pixels[size_t(v) * g.width + u] = uint8_t(std::clamp(std::lround(value), 0L, 255L));
    }
  }
  return img;
}

static nlohmann::json calibration_json(const StriperGeometry& g) {
  glm::dmat3 hm = g.homography();
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) rows.push_back({hm[0][r], hm[1][r], hm[2][r]});
  glm::dvec3 cam = g.camera_position();
  return {
      {"format", "vkterrain-striper-calibration/1"},
      {"comment",
       "image (u = column, v = row, pixel centres at integers) -> laser plane: "
       "[x, y, w] = H [u, v, 1]; x lateral (m, left positive), y height above ground (m)"},
      {"homography", rows},
      {"width", g.width},
      {"height", g.height},
      {"laser", {{"height_m", g.laser_height_m}, {"pitch_deg", g.laser_pitch_deg}}},
      {"camera",
       {{"height_m", g.camera_height_m},
        {"pitch_deg", g.camera_pitch_deg},
        {"forward_m", cam.x},
        {"focal_px", g.focal_px()},
        {"cx", 0.5 * (g.width - 1)},
        {"cy", 0.5 * (g.height - 1)}}},
  };
}

striper::Calibration calibration_of(const StriperGeometry& geometry) {
  striper::Calibration c;
  glm::dmat3 h = geometry.homography();  // glm is column-major: h[column][row]
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) c.h[r * 3 + k] = h[k][r];
  c.width = geometry.width;
  c.height = geometry.height;
  return c;
}

void write_striper_calibration(const std::string& path, const StriperGeometry& geometry) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error(path + ": cannot write");
  out << calibration_json(geometry).dump(2) << "\n";
  if (!out) throw std::runtime_error(path + ": write error");
}

namespace {

struct SetPlan {
  std::string name;
  std::vector<StriperImageSpec> specs;
  nlohmann::json attributes = nlohmann::json::object();
};

void add_terrain_blocks(SetPlan& set, const std::vector<StriperTerrain>& terrains, int per_terrain,
                        uint64_t seed, uint64_t set_id, double lux, bool indoor, bool red) {
  Rng lux_rng(mix_seed(seed, set_id * 7919 + 1));
  for (StriperTerrain t : terrains)
    for (int i = 0; i < per_terrain; ++i) {
      StriperImageSpec s;
      s.terrain = t;
      s.indoor = indoor;
      s.red_sand = red;
      // Outdoors the ambient level varies from image to image (sun, shade).
      s.lux = lux > 0 ? lux : lux_rng.uniform(300.0, 1600.0);
      s.seed = mix_seed(seed, set_id * 1000003ull + set.specs.size());
      set.specs.push_back(s);
    }
}

std::vector<int32_t> terrain_order_sequence(const SetPlan& set) {
  // Indices of the set in terrain order (asphalt, grass, gravel, sand): three transitions,
  // as 002 Sec. 3.3.5 concatenates 500 test samples of each terrain.
  std::vector<int32_t> order;
  for (int t = 0; t < kStriperTerrains; ++t)
    for (size_t i = 0; i < set.specs.size(); ++i)
      if (int(set.specs[i].terrain) == t) order.push_back(int32_t(i));
  return order;
}

}  // namespace

std::string simulate_striper_dataset(const std::string& out, const StriperDatasetOptions& o,
                                     const std::function<void(size_t, size_t)>& progress) {
  if (o.samples < 1) throw std::runtime_error("simulate striper: --samples must be at least 1");
  const int indoor =
      o.indoor_samples >= 0 ? std::max(1, o.indoor_samples) : std::max(1, o.samples / 2);
  const int red =
      o.red_sand_samples >= 0 ? std::max(1, o.red_sand_samples) : std::max(1, o.samples / 2);
  const std::vector<StriperTerrain> all = {StriperTerrain::Asphalt, StriperTerrain::Grass,
                                           StriperTerrain::Gravel, StriperTerrain::Sand};
  const std::vector<StriperTerrain> indoor_terrains = {
      StriperTerrain::Grass, StriperTerrain::Gravel, StriperTerrain::Sand};
  std::vector<SetPlan> sets;
  uint64_t id = 0;
  for (const char* name : {"train", "test", "validation"}) {
    SetPlan s{name, {}, {{"role", name}, {"lighting", "outdoor"}}};
    add_terrain_blocks(s, all, o.samples, o.seed, ++id, -1, false, false);
    sets.push_back(std::move(s));
  }
  for (double lux : kIndoorLux) {
    char name[32];
    std::snprintf(name, sizeof name, "indoor_%g", lux);
    SetPlan s{
        name, {}, {{"role", lux == kIndoorLux[0] ? "indoor_train" : "indoor_test"}, {"lux", lux}}};
    add_terrain_blocks(s, indoor_terrains, indoor, o.seed, ++id, lux, true, false);
    sets.push_back(std::move(s));
  }
  {
    SetPlan s{"red_sand", {}, {{"role", "red_sand_test"}, {"lighting", "outdoor"}}};
    add_terrain_blocks(s, {StriperTerrain::Sand}, red, o.seed, ++id, -1, false, true);
    sets.push_back(std::move(s));
  }

  namespace fs = std::filesystem;
  fs::create_directories(out);
  const StriperGeometry geometry;
  write_striper_calibration((fs::path(out) / "calibration.json").string(), geometry);

  size_t total = 0, done = 0;
  for (auto& s : sets) total += s.specs.size();
  std::mutex progress_mutex;
  nlohmann::json manifest_sets = nlohmann::json::object();
  for (auto& set : sets) {
    fs::create_directories(fs::path(out) / set.name);
    const size_t n = set.specs.size();
    std::vector<int32_t> labels(n);
    std::vector<float> lux(n), rows(n * geometry.width), heights(n * geometry.width);
    std::vector<std::string> files(n);
    std::atomic<size_t> next{0};
    std::string error;
    auto worker = [&] {
      for (size_t i; (i = next++) < n;) {
        try {
          StriperImage img = render_striper_image(geometry, set.specs[i]);
          char file[32];
          std::snprintf(file, sizeof file, "%06zu.png", i);
          files[i] = set.name + "/" + file;
          io::write_png((fs::path(out) / files[i]).string(), img.image);
          labels[i] = int32_t(set.specs[i].terrain);
          lux[i] = float(set.specs[i].lux);
          std::copy(img.line_row.begin(), img.line_row.end(), rows.begin() + i * geometry.width);
          std::copy(img.height_m.begin(), img.height_m.end(), heights.begin() + i * geometry.width);
        } catch (const std::exception& e) {
          std::lock_guard lock(progress_mutex);
          error = e.what();
          next = n;
        }
        std::lock_guard lock(progress_mutex);
        ++done;
        if (progress) progress(done, total);
      }
    };
    std::vector<std::thread> pool;
    for (int t = 1; t < std::max(1, o.threads); ++t) pool.emplace_back(worker);
    worker();
    for (auto& t : pool) t.join();
    if (!error.empty()) throw std::runtime_error(error);

    auto path = [&](const char* f) { return (fs::path(out) / set.name / f).string(); };
    io::write_npy<int32_t>(path("labels.npy"), labels, {n});
    io::write_npy<float>(path("lux.npy"), lux, {n});
    io::write_npy<float>(path("line_rows.npy"), rows, {n, size_t(geometry.width)});
    io::write_npy<float>(path("heights.npy"), heights, {n, size_t(geometry.width)});
    nlohmann::json entry = set.attributes;
    entry["count"] = n;
    entry["images"] = files;
    entry["labels"] = set.name + "/labels.npy";
    entry["lux"] = set.name + "/lux.npy";
    entry["line_rows"] = set.name + "/line_rows.npy";
    entry["heights"] = set.name + "/heights.npy";
    manifest_sets[set.name] = entry;
  }

  nlohmann::json sequences = nlohmann::json::object();
  for (const auto& set : sets)
    if (set.name == "test" || set.name == "validation")
      sequences[set.name + "_transitions"] = {{"set", set.name},
                                              {"indices", terrain_order_sequence(set)}};

  nlohmann::json manifest = {
      {"format", "vkterrain-striper/1"},
      {"seed", o.seed},
      {"width", geometry.width},
      {"height", geometry.height},
      {"terrains", {"asphalt", "grass", "gravel", "sand"}},
      {"calibration", "calibration.json"},
      {"sets", manifest_sets},
      {"sequences", sequences},
  };
  std::string manifest_path = (fs::path(out) / "manifest.json").string();
  std::ofstream mf(manifest_path);
  if (!mf) throw std::runtime_error(manifest_path + ": cannot write");
  mf << manifest.dump(1) << "\n";
  return manifest_path;
}

}  // namespace vkt::sim
