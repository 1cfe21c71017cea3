// SPDX-License-Identifier: Apache-2.0
#include "host/sim/scan_sim.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <limits>
#include <memory>
#include <numbers>
#include <stdexcept>

#include "host/common/random.h"
#include "host/grid/class_model.h"
#include "host/io/class_picture.h"
#include "host/io/image.h"
#include "host/io/npy.h"
#include "host/sensors/sensor_table.h"

namespace vkt::sim {
namespace {

constexpr float kRes = 0.1f;       // raster pixel (m)
constexpr float kExtent = 122.0f;  // raster covers [-kExtent, kExtent]^2
constexpr int kBlock = 16;         // coarse max-height block, in pixels
constexpr float kObstacleHeight = 0.25f;

// kWood: tree trunks; kPost: thin wooden fence posts (same reflectance as wood).
enum Material : uint8_t {
  kAsphalt,
  kDirt,
  kGrass,
  kRock,
  kBush,
  kWall,
  kWood,
  kMetal,
  kCar,
  kPost
};
constexpr float kReflectance[] = {0.12f, 0.25f, 0.35f, 0.45f, 0.5f, 0.6f, 0.3f, 0.7f, 0.55f, 0.3f};

// The scan's numbers: splitmix64, float uniforms and Box-Muller (host/common/random.h), so
// that a seed gives the same scan on every platform.
class Rng : public Random<SplitMix64, float> {
 public:
  explicit Rng(uint64_t seed) : Random(seed * kGoldenGamma + 0x1234567ull) {}
};

inline uint32_t hash32(uint64_t a) {
  a ^= a >> 33;
  a *= 0xff51afd7ed558ccdull;
  a ^= a >> 33;
  a *= 0xc4ceb9fe1a85ec53ull;
  a ^= a >> 33;
  return uint32_t(a);
}

// Smooth random field: random values on a lattice of `spacing` metres, bilinear in between.
class NoiseLayer {
 public:
  NoiseLayer(Rng& rng, float spacing, float amplitude) : spacing_(spacing), amp_(amplitude) {
    n_ = int(2 * kExtent / spacing) + 3;
    v_.resize(size_t(n_) * n_);
    for (auto& x : v_) x = rng.uniform(-1.0f, 1.0f);
  }
  float operator()(float x, float y) const {
    float u = (x + kExtent) / spacing_, w = (y + kExtent) / spacing_;
    int i = std::clamp(int(u), 0, n_ - 2), j = std::clamp(int(w), 0, n_ - 2);
    float fu = u - float(i), fw = w - float(j);
    fu = fu * fu * (3 - 2 * fu);
    fw = fw * fw * (3 - 2 * fw);
    const float* r0 = &v_[size_t(j) * n_ + i];
    const float* r1 = r0 + n_;
    return amp_ *
           ((r0[0] * (1 - fu) + r0[1] * fu) * (1 - fw) + (r1[0] * (1 - fu) + r1[1] * fu) * fw);
  }

 private:
  float spacing_, amp_;
  int n_;
  std::vector<float> v_;
};

struct Raster {
  int n = 0;
  std::vector<float> height, ground;  // surface, and the ground under the objects
  std::vector<uint8_t> cls, material;
  int nb = 0;
  std::vector<float> block_max;

  explicit Raster(int size)
      : n(size),
        height(size_t(size) * size),
        ground(size_t(size) * size),
        cls(size_t(size) * size),
        material(size_t(size) * size) {}
  size_t index(int ix, int iy) const { return size_t(iy) * size_t(n) + size_t(ix); }
  int to_pixel(float v) const { return int(std::floor((v + kExtent) / kRes)); }
  float pixel_center(int i) const { return -kExtent + (float(i) + 0.5f) * kRes; }
  bool inside(int ix, int iy) const { return ix >= 0 && iy >= 0 && ix < n && iy < n; }
  void build_blocks() {
    nb = (n + kBlock - 1) / kBlock;
    block_max.assign(size_t(nb) * nb, -std::numeric_limits<float>::infinity());
    for (int iy = 0; iy < n; ++iy)
      for (int ix = 0; ix < n; ++ix) {
        float& m = block_max[size_t(iy / kBlock) * nb + size_t(ix / kBlock)];
        m = std::max(m, height[index(ix, iy)]);
      }
  }
};

// Objects raise the surface above the current ground; pixels of an object higher than
// kObstacleHeight become obstacle, lower rims become rough.
struct Stamper {
  Raster& r;
  void apply(int ix, int iy, float above, Material m) {
    if (!r.inside(ix, iy) || above <= 0.0f) return;
    size_t i = r.index(ix, iy);
    r.height[i] += above;
    r.material[i] = m;
    r.cls[i] = above >= kObstacleHeight ? uint8_t(grid::kObstacle)
                                        : std::max<uint8_t>(r.cls[i], grid::kRough);
  }
  template <class Profile>  // profile(dx, dy) -> height above ground (<= 0 outside)
  void area(float cx, float cy, float radius, Material m, Profile profile) {
    int x0 = r.to_pixel(cx - radius), x1 = r.to_pixel(cx + radius);
    int y0 = r.to_pixel(cy - radius), y1 = r.to_pixel(cy + radius);
    for (int iy = y0; iy <= y1; ++iy)
      for (int ix = x0; ix <= x1; ++ix)
        apply(ix, iy, profile(r.pixel_center(ix) - cx, r.pixel_center(iy) - cy), m);
  }
  // Trunks and poles: at least the centre pixel, so thin poles are never lost.
  void cylinder(float cx, float cy, float radius, float h, Material m) {
    area(cx, cy, radius + kRes, m,
         [&](float dx, float dy) { return dx * dx + dy * dy <= radius * radius ? h : 0.0f; });
    int ix = r.to_pixel(cx), iy = r.to_pixel(cy);
    if (r.inside(ix, iy) && r.cls[r.index(ix, iy)] != grid::kObstacle) apply(ix, iy, h, m);
  }
  void dome(float cx, float cy, float radius, float h, Material m, Rng* rough = nullptr) {
    uint64_t salt = rough ? rough->next() : 0;
    area(cx, cy, radius, m, [&](float dx, float dy) {
      float d2 = (dx * dx + dy * dy) / (radius * radius);
      if (d2 >= 1.0f) return 0.0f;
      float v = h * std::sqrt(1.0f - d2);
      if (rough)
        v *= 0.75f + 0.25f *
                         float(hash32(salt ^ uint64_t(std::lround(dx * 1000)) * 31 ^
                                      uint64_t(std::lround(dy * 1000)))) /
                         4294967296.0f;
      return v;
    });
  }
  // A box of half sizes (hx, hy) rotated by yaw.
  void box(float cx, float cy, float hx, float hy, float yaw, float h, Material m) {
    float c = std::cos(yaw), s = std::sin(yaw);
    area(cx, cy, std::sqrt(hx * hx + hy * hy), m, [&](float dx, float dy) {
      float u = c * dx + s * dy, v = -s * dx + c * dy;
      return (std::abs(u) <= hx && std::abs(v) <= hy) ? h : 0.0f;
    });
  }
};

// ---- scene descriptions ------------------------------------------------------------------

struct Scene {
  // Base terrain before objects: ground height and whether a pixel is road.
  virtual void ground(float x, float y, float& h, uint8_t& cls, uint8_t& material) const = 0;
  virtual void objects(Stamper& s, Rng& rng, float density) const = 0;
  // The centre line of the drivable way through x (simulate scans drives along it).
  virtual float route_y(float) const { return 0.0f; }
  virtual ~Scene() = default;
};

struct Terrain {
  NoiseLayer hills, swell, bumps, tufts;
  Terrain(Rng& rng, float hill_amp, float swell_amp, float bump_amp)
      : hills(rng, 40.0f, hill_amp),
        swell(rng, 6.0f, swell_amp),
        bumps(rng, 0.6f, bump_amp),
        tufts(rng, 0.35f, 0.8f) {}
};

// Low vegetation up to `top`: tufts (a 0.35 m noise layer; grazing beams see the tops of the
// tufts, so the heights of returns vary from tuft to tuft) plus per-pixel blades, patchy
// through a 5 m noise layer.
float grass(float x, float y, uint64_t salt, float top, const NoiseLayer& patch,
            const NoiseLayer& tufts) {
  uint32_t h = hash32(
      salt ^ (uint64_t(uint32_t(std::lround(x * 10))) << 32 | uint32_t(std::lround(y * 10))));
  float density = std::clamp(0.6f + patch(x, y), 0.1f, 1.0f);
  float tuft = std::clamp(0.5f + tufts(x, y), 0.0f, 1.0f);
  return top * density * (0.75f * tuft + 0.25f * float(h) / 4294967296.0f);
}

bool near_road_at_origin(float x, float y) { return std::abs(y) < 8.0f && std::abs(x) < 15.0f; }

struct RuralScene : Scene {
  Terrain t;
  NoiseLayer patch;
  float amp, wavelength, phase;
  float road_half = 3.0f, ditch_depth = 0.6f;
  uint64_t salt;
  float descent_x;
  RuralScene(Rng& rng)
      : t(rng, 2.0f, 0.25f, 0.08f),
        patch(rng, 5.0f, 0.5f),
        amp(rng.uniform(4, 12)),
        wavelength(rng.uniform(120, 220)),
        phase(rng.uniform(0, 2 * std::numbers::pi_v<float>)),
        salt(rng.next()),
        descent_x(rng.uniform(-60, 60)) {}
  float center(float x) const {
    return amp *
           (std::sin(2 * std::numbers::pi_v<float> * x / wavelength + phase) - std::sin(phase));
  }
  float route_y(float x) const override { return center(x); }
  void ground(float x, float y, float& h, uint8_t& cls, uint8_t& mat) const override {
    float d = std::abs(y - center(x));
    float base = t.hills(x, y) - t.hills(0, 0);
    // A descent: the far side (y < -25 m) drops 2.5 m over 5 m between x = descent_x +- 20.
    if (y < -25.0f && std::abs(x - descent_x) < 20.0f)
      base -= 2.5f * std::clamp((-25.0f - y) / 5.0f, 0.0f, 1.0f);
    if (d <= road_half) {
      h = base + 0.003f * t.bumps(x, y) / 0.08f;
      cls = grid::kRoad;
      mat = kAsphalt;
      return;
    }
    float ditch = 0.0f;
    if (d < road_half + 2.5f)
      ditch = -ditch_depth * std::sin(std::numbers::pi_v<float> * (d - road_half) / 2.5f);
    h = base + ditch + t.swell(x, y) + t.bumps(x, y) + grass(x, y, salt, 0.3f, patch, t.tufts);
    cls = grid::kRough;
    mat = kGrass;
  }
  void objects(Stamper& s, Rng& rng, float density) const override {
    auto off_road = [&](float x, float y, float margin) {
      return std::abs(y - center(x)) > road_half + margin;
    };
    int rocks = int(120 * density), bushes = int(150 * density), trees = int(40 * density);
    for (int i = 0; i < rocks; ++i) {
      float x = rng.uniform(-kExtent, kExtent), y = rng.uniform(-kExtent, kExtent),
            r = rng.uniform(0.3f, 1.2f);
      float h = rng.uniform(0.3f, 1.1f);
      if (off_road(x, y, r + 0.5f)) s.dome(x, y, r, h, kRock);
    }
    for (int i = 0; i < bushes; ++i) {
      float x = rng.uniform(-kExtent, kExtent), y = rng.uniform(-kExtent, kExtent),
            r = rng.uniform(0.5f, 1.8f);
      float h = rng.uniform(0.6f, 1.8f);
      if (off_road(x, y, r + 0.5f)) s.dome(x, y, r, h, kBush, &rng);
    }
    for (int i = 0; i < trees; ++i) {
      float x = rng.uniform(-kExtent, kExtent), y = rng.uniform(-kExtent, kExtent);
      if (off_road(x, y, 4.0f))
        s.cylinder(x, y, rng.uniform(0.15f, 0.4f), rng.uniform(6, 14), kWood);
    }
    // Fence posts every 4 m along the left side, 5 m from the road centre line.
    for (float x = -kExtent; x < kExtent;
         x += 4.0f * std::max(0.25f, 1.0f / std::max(density, 0.01f))) {
      s.cylinder(x, center(x) + road_half + 3.0f, rng.uniform(0.05f, 0.08f), 1.3f, kPost);
    }
    // A 1 m stone wall segment on the right side.
    float wx = rng.uniform(-50, 50);
    for (float x = wx - 15; x < wx + 15; x += 0.1f)
      s.box(x, center(x) - road_half - 6.0f, 0.06f, 0.3f, 0.0f, 1.0f, kRock);
  }
};

struct UrbanScene : Scene {
  Terrain t;
  NoiseLayer patch;
  float street_pitch = 60.0f, road_half = 5.0f, sidewalk = 3.0f;
  float cross_offset;
  uint64_t salt;
  UrbanScene(Rng& rng)
      : t(rng, 0.4f, 0.05f, 0.04f),
        patch(rng, 4.0f, 0.5f),
        cross_offset(rng.uniform(-30, 30)),
        salt(rng.next()) {}
  // Distance to the nearest street centre line (streets along x at y = k * pitch and along y
  // at x = cross_offset + k * pitch).
  float street_distance(float x, float y) const {
    auto d = [&](float v) { return std::abs(v - street_pitch * std::round(v / street_pitch)); };
    return std::min(d(y), d(x - cross_offset));
  }
  void ground(float x, float y, float& h, uint8_t& cls, uint8_t& mat) const override {
    float d = street_distance(x, y);
    float base = t.hills(x, y) - t.hills(0, 0);
    if (d <= road_half) {
      h = base + 0.003f * t.bumps(x, y) / 0.04f;
      cls = grid::kRoad;
      mat = kAsphalt;
    } else if (d <= road_half + 0.3f) {  // curb
      h = base + 0.15f;
      cls = grid::kRough;
      mat = kAsphalt;
    } else if (d <= road_half + sidewalk) {
      h = base + 0.15f + 0.002f * t.bumps(x, y) / 0.04f;
      cls = grid::kRoad;
      mat = kAsphalt;
    } else {  // lawns between buildings
      h = base + 0.15f + t.swell(x, y) + t.bumps(x, y) + grass(x, y, salt, 0.15f, patch, t.tufts);
      cls = grid::kRough;
      mat = kGrass;
    }
  }
  void objects(Stamper& s, Rng& rng, float density) const override {
    // Buildings: one per block quadrant, set back 2-8 m from the sidewalk.
    for (float bx = -120; bx <= 120; bx += street_pitch)
      for (float by = -120; by <= 120; by += street_pitch) {
        float cx = cross_offset + bx + street_pitch / 2, cy = by + street_pitch / 2;
        float room = street_pitch / 2 - road_half - sidewalk;
        float hx = room - rng.uniform(2, 8), hy = room - rng.uniform(2, 8), h = rng.uniform(6, 20);
        // Walls only (hollow): rays hit the outer faces, the inside is never seen.
        s.box(cx, cy + hy, hx, 0.2f, 0, h, kWall);
        s.box(cx, cy - hy, hx, 0.2f, 0, h, kWall);
        s.box(cx + hx, cy, 0.2f, hy, 0, h, kWall);
        s.box(cx - hx, cy, 0.2f, hy, 0, h, kWall);
      }
    int cars = int(60 * density), poles = int(80 * density), trees = int(50 * density),
        hedges = int(40 * density);
    for (int i = 0; i < cars; ++i) {  // parked along the street edge, never next to the vehicle
      float x = rng.uniform(-kExtent, kExtent), side = rng.uniform() < 0.5f ? -1.0f : 1.0f;
      float y = street_pitch * std::round(rng.uniform(-2, 2)) + side * (road_half - 1.1f);
      if (near_road_at_origin(x, y) && std::abs(x) < 12) continue;
      s.box(x, y, 2.25f, 0.9f, 0.0f, rng.uniform(1.4f, 1.7f), kCar);
    }
    for (int i = 0; i < poles; ++i) {
      float x = rng.uniform(-kExtent, kExtent), side = rng.uniform() < 0.5f ? -1.0f : 1.0f;
      float y =
          street_pitch * std::round(rng.uniform(-2, 2)) + side * (road_half + sidewalk - 0.5f);
      s.cylinder(x, y, rng.uniform(0.06f, 0.12f), rng.uniform(3, 7), kMetal);
    }
    for (int i = 0; i < trees + hedges; ++i) {
      float x = rng.uniform(-kExtent, kExtent), y = rng.uniform(-kExtent, kExtent);
      if (street_distance(x, y) < road_half + sidewalk + 1.5f) continue;
      if (i < trees)
        s.cylinder(x, y, rng.uniform(0.15f, 0.3f), rng.uniform(5, 10), kWood);
      else
        s.dome(x, y, rng.uniform(0.6f, 1.2f), rng.uniform(0.5f, 1.2f), kBush, &rng);
    }
  }
};

struct ForestScene : Scene {
  Terrain t;
  NoiseLayer patch;
  float amp, wavelength, phase, track_half = 1.75f;
  uint64_t salt;
  ForestScene(Rng& rng)
      : t(rng, 3.5f, 0.35f, 0.1f),
        patch(rng, 3.0f, 0.5f),
        amp(rng.uniform(3, 8)),
        wavelength(rng.uniform(80, 150)),
        phase(rng.uniform(0, 2 * std::numbers::pi_v<float>)),
        salt(rng.next()) {}
  float center(float x) const {
    return amp *
           (std::sin(2 * std::numbers::pi_v<float> * x / wavelength + phase) - std::sin(phase));
  }
  float route_y(float x) const override { return center(x); }
  void ground(float x, float y, float& h, uint8_t& cls, uint8_t& mat) const override {
    float d = std::abs(y - center(x));
    float base = t.hills(x, y) - t.hills(0, 0);
    if (d <= track_half) {
      h = base + 0.006f * t.bumps(x, y) / 0.1f;
      cls = grid::kRoad;
      mat = kDirt;
      return;
    }
    h = base + t.swell(x, y) + t.bumps(x, y) + grass(x, y, salt, 0.4f, patch, t.tufts);
    cls = grid::kRough;
    mat = kGrass;
  }
  void objects(Stamper& s, Rng& rng, float density) const override {
    auto off_track = [&](float x, float y, float margin) {
      return std::abs(y - center(x)) > track_half + margin;
    };
    int trees = int(1200 * density), bushes = int(500 * density), rocks = int(200 * density);
    for (int i = 0; i < trees; ++i) {
      float x = rng.uniform(-kExtent, kExtent), y = rng.uniform(-kExtent, kExtent),
            r = rng.uniform(0.12f, 0.45f);
      if (off_track(x, y, r + 1.0f)) s.cylinder(x, y, r, rng.uniform(8, 20), kWood);
    }
    for (int i = 0; i < bushes; ++i) {
      float x = rng.uniform(-kExtent, kExtent), y = rng.uniform(-kExtent, kExtent),
            r = rng.uniform(0.4f, 1.5f);
      if (off_track(x, y, r + 0.5f)) s.dome(x, y, r, rng.uniform(0.5f, 1.6f), kBush, &rng);
    }
    for (int i = 0; i < rocks; ++i) {
      float x = rng.uniform(-kExtent, kExtent), y = rng.uniform(-kExtent, kExtent),
            r = rng.uniform(0.3f, 1.0f);
      if (off_track(x, y, r + 0.5f)) s.dome(x, y, r, rng.uniform(0.3f, 1.0f), kRock);
    }
  }
};

// A calibration scene for tests: flat road everywhere and one 2.5 m wall 10 m ahead,
// 10 m wide, whose shadow must receive no returns.
struct WallTestScene : Scene {
  void ground(float, float, float& h, uint8_t& cls, uint8_t& mat) const override {
    h = 0.0f;
    cls = grid::kRoad;
    mat = kAsphalt;
  }
  void objects(Stamper& s, Rng&, float) const override {
    s.box(10.15f, 0.0f, 0.15f, 5.0f, 0.0f, 2.5f, kWall);
  }
};

std::unique_ptr<Scene> make_scene(const std::string& name, Rng& rng) {
  if (name == "test-wall") return std::make_unique<WallTestScene>();
  if (name == "rural") return std::make_unique<RuralScene>(rng);
  if (name == "urban") return std::make_unique<UrbanScene>(rng);
  if (name == "forest") return std::make_unique<ForestScene>(rng);
  throw std::invalid_argument("unknown scene '" + name + "' (expected urban, rural or forest)");
}

Raster build_raster(const Scene& scene, Rng& rng, float density) {
  Raster r(int(std::lround(2 * kExtent / kRes)));
  for (int iy = 0; iy < r.n; ++iy) {
    float y = r.pixel_center(iy);
    for (int ix = 0; ix < r.n; ++ix) {
      size_t i = r.index(ix, iy);
      scene.ground(r.pixel_center(ix), y, r.height[i], r.cls[i], r.material[i]);
    }
  }
  r.ground = r.height;
  Stamper s{r};
  scene.objects(s, rng, density);
  // Terrain steeper than 45 degrees is an obstacle (a slope the vehicle cannot climb). The slope
  // is that of the ground under the objects (objects are judged by their height above it, so
  // the pixels next to a car or a rock's rim are not "steep"), over a vehicle-scale baseline of
  // 2 * kSlopeHalfBase (grass blades and tufts do not make a slope).
  constexpr int kSlopeHalfBase = 5;  // pixels: 1 m baseline
  const float inv_base = 1.0f / (2 * kSlopeHalfBase * kRes);
  const size_t row = size_t(r.n);
  for (int iy = kSlopeHalfBase; iy + kSlopeHalfBase < r.n; ++iy)
    for (int ix = kSlopeHalfBase; ix + kSlopeHalfBase < r.n; ++ix) {
      size_t i = r.index(ix, iy);
      if (r.cls[i] == grid::kObstacle) continue;
      float gx = (r.ground[i + kSlopeHalfBase] - r.ground[i - kSlopeHalfBase]) * inv_base;
      float gy =
          (r.ground[i + kSlopeHalfBase * row] - r.ground[i - kSlopeHalfBase * row]) * inv_base;
      if (gx * gx + gy * gy > 1.0f) r.cls[i] = grid::kObstacle;
    }
  r.build_blocks();
  return r;
}

// 2-D Amanatides-Woo walk over cells of size `cell` (in metres, cells indexed from -kExtent)
// along the ray's horizontal projection, between distances t0 and t1 along the 3-D ray.
// visit(ix, iy, ta, tb) returns true to stop.
template <class Visit>
bool walk(glm::vec3 o, glm::vec3 d, float t0, float t1, float cell, Visit visit) {
  float px = o.x + d.x * t0 + kExtent, py = o.y + d.y * t0 + kExtent;
  int ix = int(std::floor(px / cell)), iy = int(std::floor(py / cell));
  int sx = d.x > 0 ? 1 : -1, sy = d.y > 0 ? 1 : -1;
  const float inf = std::numeric_limits<float>::infinity();
  float tdx = d.x != 0 ? cell / std::abs(d.x) : inf, tdy = d.y != 0 ? cell / std::abs(d.y) : inf;
  float tx = d.x != 0 ? t0 + ((float(ix + (sx > 0)) * cell) - px) / d.x : inf;
  float ty = d.y != 0 ? t0 + ((float(iy + (sy > 0)) * cell) - py) / d.y : inf;
  float t = t0;
  while (t < t1) {
    float tn = std::min({tx, ty, t1});
    if (visit(ix, iy, t, tn)) return true;
    t = tn;
    if (tx <= ty)
      ix += sx, tx += tdx;
    else
      iy += sy, ty += tdy;
  }
  return false;
}

// Distance along the ray to the first surface hit, or -1; `pixel` = the raster pixel hit (the
// pixel whose face or top the ray met: recomputing it from the hit point can land on the pixel
// in front of a vertical face).
float cast(const Raster& r, glm::vec3 o, glm::vec3 d, float t_max, size_t& pixel) {
  float hit = -1.0f;
  const float block = kRes * kBlock;
  walk(o, d, 0.0f, t_max, block, [&](int bx, int by, float ta, float tb) {
    if (bx < 0 || by < 0 || bx >= r.nb || by >= r.nb) return true;  // left the scene
    float zlow = o.z + d.z * (d.z < 0 ? tb : ta);
    if (zlow > r.block_max[size_t(by) * r.nb + size_t(bx)]) return false;
    return walk(o, d, ta, tb, kRes, [&](int ix, int iy, float a, float b) {
      if (!r.inside(ix, iy)) return false;
      float h = r.height[r.index(ix, iy)];
      float za = o.z + d.z * a, zb = o.z + d.z * b;
      if (std::min(za, zb) > h) return false;
      hit = za <= h ? a : a + (h - za) / d.z;  // a vertical face, or the top surface
      pixel = r.index(ix, iy);
      return true;
    });
  });
  return hit;
}

}  // namespace

std::vector<std::string> scene_names() { return {"urban", "rural", "forest", "test-wall"}; }

std::vector<std::string> truth_source_names() {
  return {"none", "ground", "rock", "bush", "wall", "tree", "post", "car", "steep"};
}

// The sensor's figures with the options' overrides, and the simulator's stand-ins where the
// table has none (ScanSimOptions).
struct SimSensor {
  const std::vector<float>* elevations_deg;
  int azimuth_steps;
  float min_range_m, max_range_m, range_noise_m;
};

float figure_or(std::optional<float> given, float table, float fallback) {
  return given ? *given : std::isfinite(table) ? table : fallback;
}

SimSensor sim_sensor(const ScanSimOptions& o) {
  const sensors::SensorSpec* s = sensors::find_sensor(o.sensor);
  if (!s)
    throw std::invalid_argument("unknown sensor '" + o.sensor + "' (one of " +
                                sensors::sensor_names() + ")");
  SimSensor r{&s->elevations_deg, o.azimuth_steps.value_or(s->azimuth_steps),
              figure_or(o.min_range_m, s->min_range_m, 2.5f),
              figure_or(o.max_range_m, s->max_range_m, 120.0f),
              figure_or(o.range_noise_m, s->range_noise_m, 0.02f)};
  if (!o.max_range_m) r.max_range_m = std::min(r.max_range_m, 120.0f);  // the scene's edge
  if (r.azimuth_steps < 16 || r.azimuth_steps > 100000)
    throw std::invalid_argument("azimuth steps must be 16 .. 100000");
  if (!(r.max_range_m > 3.0f && r.max_range_m <= 120.0f))
    throw std::invalid_argument("max range must be in (3, 120] m");
  if (!(r.min_range_m >= 0.0f && r.min_range_m < 3.0f))
    throw std::invalid_argument("min range must be in [0, 3) m");
  if (!(r.range_noise_m >= 0.0f && r.range_noise_m < 1.0f))
    throw std::invalid_argument("range noise must be in [0, 1) m");
  return r;
}

// Every shot of one turn from `origin` with the sensor-to-world rotation R; the returns in the
// sensor frame, with the raster pixel each hit and its height above the ground there. Returns
// the shots fired. The random draws are two a shot, in shot order (a seed's bytes depend on it).
size_t cast_scan(const Raster& r, const SimSensor& sensor, glm::vec3 origin, const glm::mat3& R,
                 Rng& rng, io::PointCloud& points, std::vector<uint32_t>& hit_pixel,
                 std::vector<float>& hit_above) {
  const std::vector<float>& elevations = *sensor.elevations_deg;
  size_t shots = 0;
  for (int a = 0; a < sensor.azimuth_steps; ++a) {
    float az = 2 * std::numbers::pi_v<float> * float(a) / float(sensor.azimuth_steps);
    for (size_t laser = 0; laser < elevations.size(); ++laser) {
      float el = elevations[laser] * std::numbers::pi_v<float> / 180.0f;
      glm::vec3 ds(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
      glm::vec3 dw = R * ds;
      ++shots;
      float noise = rng.normal() * sensor.range_noise_m;
      float intensity_noise = rng.normal() * 0.03f;
      size_t px = 0;
      float t = cast(r, origin, dw, sensor.max_range_m, px);
      if (t < 0) continue;
      float range = t + noise;
      if (range < sensor.min_range_m || range > sensor.max_range_m) continue;
      float refl = kReflectance[r.material[px]];
      hit_pixel.push_back(uint32_t(px));
      hit_above.push_back(origin.z + dw.z * t - r.ground[px]);
      glm::vec3 p = ds * range;  // the sensor measures along its own beam
      points.push_back({p.x, p.y, p.z, std::clamp(refl + intensity_noise, 0.0f, 1.0f)});
    }
  }
  return shots;
}

SimulatedScan simulate_scan(const ScanSimOptions& o) {
  o.grid.validate();
  const SimSensor sensor = sim_sensor(o);
  if (!(o.sensor_height_m > 0.3f && o.sensor_height_m < 10.0f))
    throw std::invalid_argument("sensor height must be in (0.3, 10) m");
  if (!(o.attitude_sigma_deg >= 0.0f && o.attitude_sigma_deg <= 10.0f))
    throw std::invalid_argument("attitude sigma must be in [0, 10] deg");
  if (!(o.obstacle_density >= 0.0f && o.obstacle_density <= 10.0f))
    throw std::invalid_argument("obstacle density must be in [0, 10]");
  Rng rng(o.seed);
  auto scene = make_scene(o.scene, rng);
  Raster r = build_raster(*scene, rng, o.obstacle_density);

  SimulatedScan out;
  auto clipped = [&](float sigma) { return std::clamp(rng.normal(), -3.0f, 3.0f) * sigma; };
  out.pitch_deg = clipped(o.attitude_sigma_deg);
  out.roll_deg = clipped(o.attitude_sigma_deg);
  // Sensor frame -> level frame: pitch about y (nose down for positive pitch), then roll about x.
  glm::mat4 rot = glm::rotate(glm::mat4(1.0f), glm::radians(out.pitch_deg), glm::vec3(0, 1, 0));
  rot = glm::rotate(rot, glm::radians(out.roll_deg), glm::vec3(1, 0, 0));
  glm::mat3 R(rot);
  const size_t o_idx = r.index(r.to_pixel(0.0f), r.to_pixel(0.0f));
  glm::vec3 origin(0.0f, 0.0f, r.height[o_idx] + o.sensor_height_m);

  const size_t beams = sensor.elevations_deg->size();
  out.points.reserve(size_t(sensor.azimuth_steps) * beams);
  constexpr uint32_t kOutside = std::numeric_limits<uint32_t>::max();
  std::vector<uint32_t> hit_pixel;  // per point: the raster pixel the return came from
  std::vector<float>
      hit_above;  // per point: height of the (noise-free) hit above the ground under it
  hit_pixel.reserve(size_t(sensor.azimuth_steps) * beams);
  hit_above.reserve(size_t(sensor.azimuth_steps) * beams);
  out.shots = cast_scan(r, sensor, origin, R, rng, out.points, hit_pixel, hit_above);

  // Truth in the level frame at the sensor, then unknown where no return was binned.
  const GridSpec& g = o.grid;
  const int n = g.cells_per_side();
  out.rows = out.cols = n;
  out.truth.assign(size_t(n) * n, grid::kUnknown);
  out.truth_source.assign(size_t(n) * n, kSourceNone);
  out.obstacle_returns.assign(size_t(n) * n, 0);
  out.visible_obstacle_returns.assign(size_t(n) * n, 0);
  out.object_height.assign(size_t(n) * n, 0.0f);
  auto above = [&](size_t px) { return r.height[px] - r.ground[px]; };
  auto source_of = [&](size_t px) -> uint8_t {  // an obstacle pixel's source
    if (above(px) < kObstacleHeight) return kSourceSteep;
    switch (r.material[px]) {
      case kRock: return kSourceRock;
      case kBush: return kSourceBush;
      case kWall: return kSourceWall;
      case kWood: return kSourceTree;
      case kMetal:
      case kPost: return kSourcePost;
      case kCar: return kSourceCar;
      default: return kSourceSteep;
    }
  };
  std::vector<uint8_t> has_points(size_t(n) * n, 0);
  std::vector<uint32_t> tallest_hit(size_t(n) * n,
                                    kOutside);  // tallest obstacle pixel a return hit
  const grid::CellIndexer cells_of(g);
  for (size_t i = 0; i < out.points.size(); ++i) {
    int64_t c = cells_of.index(out.points[i].x, out.points[i].y);
    if (c < 0) continue;
    has_points[size_t(c)] = 1;
    uint32_t px = hit_pixel[i];
    if (px == kOutside || r.cls[px] != grid::kObstacle) continue;
    out.obstacle_returns[size_t(c)] =
        uint16_t(std::min<int>(out.obstacle_returns[size_t(c)] + 1, 65535));
    if (hit_above[i] >= kObstacleHeight) {
      out.visible_obstacle_returns[size_t(c)] =
          uint16_t(std::min<int>(out.visible_obstacle_returns[size_t(c)] + 1, 65535));
    }
    uint32_t& t = tallest_hit[size_t(c)];
    if (t == kOutside || above(px) > above(t)) t = px;
  }
  const float half = g.half_extent();
  for (int row = 0; row < n; ++row) {
    float x_hi = half - float(row) * g.cell_m, x_lo = x_hi - g.cell_m;
    int px0 = r.to_pixel(x_lo + 0.5f * kRes), px1 = std::max(px0, r.to_pixel(x_hi - 0.5f * kRes));
    for (int col = 0; col < n; ++col) {
      size_t c = size_t(row) * n + col;
      if (!has_points[c]) continue;
      float y_hi = half - float(col) * g.cell_m, y_lo = y_hi - g.cell_m;
      int py0 = r.to_pixel(y_lo + 0.5f * kRes), py1 = std::max(py0, r.to_pixel(y_hi - 0.5f * kRes));
      int road = 0, obstacle = 0, total = 0;
      size_t tallest_obstacle = kOutside;
      float top = 0.0f;
      for (int iy = py0; iy <= py1; ++iy)
        for (int ix = px0; ix <= px1; ++ix) {
          size_t px = r.index(ix, iy);
          uint8_t k = r.cls[px];
          top = std::max(top, above(px));
          if (k == grid::kObstacle &&
              (tallest_obstacle == kOutside || above(px) > above(tallest_obstacle)))
            tallest_obstacle = px;
          obstacle += k == grid::kObstacle;
          road += k == grid::kRoad;
          ++total;
        }
      out.object_height[c] = top;
      bool seen_obstacle = tallest_hit[c] != kOutside;
      if (seen_obstacle || 2 * obstacle >= total) {
        out.truth[c] = grid::kObstacle;
        out.truth_source[c] = source_of(seen_obstacle ? tallest_hit[c] : tallest_obstacle);
      } else {
        out.truth[c] = 2 * road >= total ? grid::kRoad : grid::kRough;
        out.truth_source[c] = kSourceGround;
      }
    }
  }
  return out;
}

void write_simulated_scan(const std::string& dir, const SimulatedScan& scan) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error(dir + ": cannot create directory (" + ec.message() + ")");
  io::write_point_cloud(dir + "/scan.bin", scan.points);
  io::write_npy<uint8_t>(dir + "/truth.npy", scan.truth, {size_t(scan.rows), size_t(scan.cols)});
  io::ClassGrid grid{scan.truth, scan.rows, scan.cols, "truth"};
  io::write_class_picture(dir + "/truth.png", std::span<const io::ClassGrid>(&grid, 1));
}

namespace {

constexpr float kRouteHalf = 80.0f;  // the drive goes back and forth over x in +-80 m
constexpr float kMoverLateral = 3.0f, kMoverHalfLength = 2.25f, kMoverHalfWidth = 0.9f;
constexpr float kMoverHeight = 1.5f;

// Where the vehicle is after driving s metres: x, y on the route and the heading.
struct RoutePoint {
  float x, y, yaw;
};
RoutePoint route_at(const Scene& scene, double s) {
  const double period = 4.0 * kRouteHalf;
  double p = std::fmod(s + kRouteHalf, period);  // frame 0 at x = 0, heading +x
  const bool forward = p < 2 * kRouteHalf;
  const float x = float(forward ? p - kRouteHalf : 3 * kRouteHalf - p);
  const float dy = scene.route_y(x + 0.5f) - scene.route_y(x - 0.5f);
  const float yaw = std::atan2(forward ? dy : -dy, forward ? 1.0f : -1.0f);
  return {x, scene.route_y(x), yaw};
}

// SemanticKITTI raw id of a return from pixel px (moving: a mover's pixel).
uint32_t raw_label(const Raster& r, size_t px, bool moving) {
  if (moving) return 252;
  if (r.cls[px] == grid::kRoad) return 40;
  if (r.cls[px] == grid::kRough) return 72;
  switch (r.material[px]) {
    case kCar: return 10;
    case kWall: return 50;
    case kWood: return 71;
    case kBush: return 70;
    case kPost:
    case kMetal: return 80;
    default: return 51;  // rocks, steep ground: "fence", an obstacle class of the truth rule
  }
}

// A mover stamped into the raster for one frame, and taken out again (the pixels it changed
// and the blocks over them restored).
class MoverStamp {
 public:
  MoverStamp(Raster& r, float cx, float cy, float yaw) : r_(r) {
    const float reach = std::hypot(kMoverHalfLength, kMoverHalfWidth) + kRes;
    x0_ = std::max(0, r.to_pixel(cx - reach)), x1_ = std::min(r.n - 1, r.to_pixel(cx + reach));
    y0_ = std::max(0, r.to_pixel(cy - reach)), y1_ = std::min(r.n - 1, r.to_pixel(cy + reach));
    for (int iy = y0_; iy <= y1_; ++iy)
      for (int ix = x0_; ix <= x1_; ++ix) {
        const size_t i = r.index(ix, iy);
        saved_.push_back({i, r.height[i], r.cls[i], r.material[i]});
      }
    Stamper{r}.box(cx, cy, kMoverHalfLength, kMoverHalfWidth, yaw, kMoverHeight, kCar);
    refresh();
  }
  ~MoverStamp() {
    for (const Saved& v : saved_) r_.height[v.i] = v.h, r_.cls[v.i] = v.c, r_.material[v.i] = v.m;
    refresh();
  }
  MoverStamp(const MoverStamp&) = delete;
  MoverStamp& operator=(const MoverStamp&) = delete;
  bool covers(size_t px) const {  // a pixel the mover raised
    for (const Saved& v : saved_)
      if (v.i == px) return r_.height[px] != v.h;
    return false;
  }
  bool near(size_t px) const {
    const int ix = int(px % size_t(r_.n)), iy = int(px / size_t(r_.n));
    return ix >= x0_ && ix <= x1_ && iy >= y0_ && iy <= y1_;
  }

 private:
  struct Saved {
    size_t i;
    float h;
    uint8_t c, m;
  };
  void refresh() {  // the max-height blocks over the box
    for (int by = y0_ / kBlock; by <= y1_ / kBlock; ++by)
      for (int bx = x0_ / kBlock; bx <= x1_ / kBlock; ++bx) {
        float m = -std::numeric_limits<float>::infinity();
        for (int iy = by * kBlock; iy < std::min(r_.n, (by + 1) * kBlock); ++iy)
          for (int ix = bx * kBlock; ix < std::min(r_.n, (bx + 1) * kBlock); ++ix)
            m = std::max(m, r_.height[r_.index(ix, iy)]);
        r_.block_max[size_t(by) * size_t(r_.nb) + size_t(bx)] = m;
      }
  }
  Raster& r_;
  int x0_ = 0, x1_ = 0, y0_ = 0, y1_ = 0;
  std::vector<Saved> saved_;
};

}  // namespace

void simulate_drive(const DriveSimOptions& o, const std::function<void(const DriveFrame&)>& each) {
  const SimSensor sensor = sim_sensor(o.scan);
  if (o.frames < 1 || o.frames > 100000) throw std::invalid_argument("frames must be 1 .. 100000");
  if (!(o.speed_mps >= 0.0f && o.speed_mps <= 50.0f))
    throw std::invalid_argument("speed must be in [0, 50] m/s");
  if (o.movers < 0 || o.movers > 16) throw std::invalid_argument("movers must be 0 .. 16");
  if (!(o.scan.sensor_height_m > 0.3f && o.scan.sensor_height_m < 10.0f))
    throw std::invalid_argument("sensor height must be in (0.3, 10) m");
  if (!(o.scan.obstacle_density >= 0.0f && o.scan.obstacle_density <= 10.0f))
    throw std::invalid_argument("obstacle density must be in [0, 10]");
  Rng rng(o.scan.seed);
  auto scene = make_scene(o.scan.scene, rng);
  Raster r = build_raster(*scene, rng, o.scan.obstacle_density);
  DriveFrame f;
  std::vector<uint32_t> hit_pixel;
  std::vector<float> hit_above;
  for (int k = 0; k < o.frames; ++k) {
    f.index = k;
    f.time_s = 0.1 * k;
    const double s = double(o.speed_mps) * f.time_s;
    const RoutePoint v = route_at(*scene, s);
    std::vector<std::unique_ptr<MoverStamp>> movers;
    for (int m = 0; m < o.movers; ++m) {  // ahead by 40 m, closing at 2 v, every 80 m anew
      const double ahead = 40.0 - std::fmod(2.0 * s + 80.0 * m / o.movers, 80.0);
      const RoutePoint c = route_at(*scene, s + ahead);
      const float lx = -std::sin(v.yaw) * kMoverLateral, ly = std::cos(v.yaw) * kMoverLateral;
      movers.push_back(std::make_unique<MoverStamp>(r, c.x + lx, c.y + ly, c.yaw));
    }
    const size_t under = r.index(r.to_pixel(v.x), r.to_pixel(v.y));
    const glm::vec3 origin(v.x, v.y, r.height[under] + o.scan.sensor_height_m);
    const glm::mat3 R(glm::rotate(glm::mat4(1.0f), v.yaw, glm::vec3(0, 0, 1)));
    f.points.clear();
    hit_pixel.clear();
    hit_above.clear();
    cast_scan(r, sensor, origin, R, rng, f.points, hit_pixel, hit_above);
    f.labels.resize(f.points.size());
    for (size_t i = 0; i < f.points.size(); ++i) {
      bool moving = false;
      for (const auto& m : movers)
        moving = moving || (m->near(hit_pixel[i]) && m->covers(hit_pixel[i]));
      f.labels[i] = raw_label(r, hit_pixel[i], moving);
    }
    const float c = std::cos(v.yaw), sn = std::sin(v.yaw);
    f.pose = {c, -sn, 0, origin.x, sn, c, 0, origin.y, 0, 0, 1, origin.z};
    movers.clear();  // out of the scene before the next frame
    each(f);
  }
}

int write_simulated_drive(const std::string& dir, const DriveSimOptions& o) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(fs::path(dir) / "velodyne", ec);
  if (!ec) fs::create_directories(fs::path(dir) / "labels", ec);
  if (ec) throw std::runtime_error(dir + ": cannot create directory (" + ec.message() + ")");
  // KITTI's velodyne -> camera-0 axes (x_cam = -y, y_cam = -z, z_cam = x) and a small offset.
  const std::array<double, 12> tr{0, -1, 0, 0.0, 0, 0, -1, -0.08, 1, 0, 0, -0.27};
  auto line = [](const std::array<double, 12>& m) {
    std::string s;
    char buf[32];
    for (size_t k = 0; k < 12; ++k) {
      std::snprintf(buf, sizeof buf, "%s%.9e", k ? " " : "", m[k]);
      s += buf;
    }
    return s + "\n";
  };
  // P = Tr * T * Tr^-1 (so that inv(Tr) * P * Tr = T); Tr^-1 of a rotation with offset.
  auto mul = [](const std::array<double, 12>& a, const std::array<double, 12>& b) {
    std::array<double, 12> c{};
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 4; ++j) {
        double v = j == 3 ? a[size_t(4 * i + 3)] : 0.0;
        for (int k = 0; k < 3; ++k) v += a[size_t(4 * i + k)] * b[size_t(4 * k + j)];
        c[size_t(4 * i + j)] = v;
      }
    return c;
  };
  std::array<double, 12> tr_inv{};
  for (int i = 0; i < 3; ++i) {
    double t = 0;
    for (int j = 0; j < 3; ++j) {
      tr_inv[size_t(4 * i + j)] = tr[size_t(4 * j + i)];
      t -= tr[size_t(4 * j + i)] * tr[size_t(4 * j + 3)];
    }
    tr_inv[size_t(4 * i + 3)] = t;
  }
  std::string poses, sensor_poses, times;
  int frames = 0;
  simulate_drive(o, [&](const DriveFrame& f) {
    char name[32];
    std::snprintf(name, sizeof name, "%06d", f.index);
    io::write_point_cloud((fs::path(dir) / "velodyne" / (std::string(name) + ".bin")).string(),
                          f.points);
    io::write_file_bytes(
        (fs::path(dir) / "labels" / (std::string(name) + ".label")).string(),
        std::span(reinterpret_cast<const uint8_t*>(f.labels.data()), f.labels.size() * 4));
    poses += line(mul(mul(tr, f.pose), tr_inv));
    sensor_poses += line(f.pose);
    char t[32];
    std::snprintf(t, sizeof t, "%.6e\n", f.time_s);
    times += t;
    ++frames;
  });
  auto text = [&](const std::string& file, const std::string& body) {
    io::write_file_bytes((fs::path(dir) / file).string(),
                         std::span(reinterpret_cast<const uint8_t*>(body.data()), body.size()));
  };
  text("poses.txt", poses);
  text("sensor_poses.txt", sensor_poses);
  text("times.txt", times);
  const std::string p0 =
      "7.188560000e+02 0 6.071928000e+02 0 0 7.188560000e+02 1.852157000e+02 0 0 0 1 0";
  text("calib.txt",
       "P0: " + p0 + "\nP1: " + p0 + "\nP2: " + p0 + "\nP3: " + p0 + "\nTr: " + line(tr));
  return frames;
}

}  // namespace vkt::sim
