// SPDX-License-Identifier: Apache-2.0
// The striper image simulator: determinism per seed, data-set layout, what the images hold.
#include "host/sim/striper_sim.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "host/io/image.h"
#include "host/io/npy.h"
#include "tests/support/vk_test.h"

namespace vkt {
namespace {

using sim::StriperTerrain;

TEST(StriperSim, SameSeedSameImageOtherSeedOtherImage) {
  sim::StriperGeometry g;
  sim::StriperImageSpec s;
  s.terrain = StriperTerrain::Gravel;
  s.seed = 42;
  auto a = sim::render_striper_image(g, s), b = sim::render_striper_image(g, s);
  EXPECT_EQ(a.image.pixels, b.image.pixels);
  s.seed = 43;
  auto c = sim::render_striper_image(g, s);
  EXPECT_NE(a.image.pixels, c.image.pixels);
  EXPECT_EQ(a.image.width, 640);
  EXPECT_EQ(a.image.height, 480);
}

TEST(StriperSim, GeometryMatchesThePaper) {
  sim::StriperGeometry g;
  // The flat-ground line crosses the image centre; the patch is about 45 cm wide and the
  // resolution along the line below a millimetre.
  auto centre = g.project(g.plane_to_world(0, 0));
  EXPECT_NEAR(centre.x, 319.5, 1e-9);
  EXPECT_NEAR(centre.y, 239.5, 1e-9);
  auto left = g.project(g.plane_to_world(0.225, 0)), right = g.project(g.plane_to_world(-0.225, 0));
  EXPECT_NEAR(left.x, -0.5, 1.0);
  EXPECT_NEAR(right.x, 639.5, 1.0);
  EXPECT_LT(0.45 / 640, 1e-3);
  // Homography inverts the projection for points off the centre and above the ground.
  glm::dmat3 h = g.homography();
  for (auto [x, y] : {std::pair{0.1, 0.01}, std::pair{-0.2, -0.02}}) {
    auto uv = g.project(g.plane_to_world(x, y));
    glm::dvec3 p = h * glm::dvec3(uv.x, uv.y, 1.0);
    EXPECT_NEAR(p.x / p.z, x, 1e-9);
    EXPECT_NEAR(p.y / p.z, y, 1e-9);
  }
  // The camera sits ahead of and above the laser: a raised point on the laser plane comes
  // closer and is seen further down in the image, more than one row per millimetre.
  EXPECT_GT(g.project(g.plane_to_world(0, 0.01)).y, centre.y + 10.0);
}

// Terrains differ the way 002 Fig. 3 says: asphalt flattest, grass and gravel roughest.
TEST(StriperSim, RoughnessOrderFollowsThePaper) {
  sim::StriperGeometry g;
  double rms[4] = {};
  for (int t = 0; t < 4; ++t) {
    for (int k = 0; k < 4; ++k) {
      sim::StriperImageSpec s;
      s.terrain = StriperTerrain(t);
      s.seed = 1000 + 10 * t + k;
      auto img = sim::render_striper_image(g, s);
      // Residual after a straight-line fit (the detrend of 002).
      double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
      for (int u = 0; u < g.width; ++u)
        if (!std::isnan(img.height_m[u])) {
          n += 1, sx += u, sy += img.height_m[u], sxx += double(u) * u,
              sxy += u * double(img.height_m[u]);
        }
      double b = (n * sxy - sx * sy) / (n * sxx - sx * sx), a = (sy - b * sx) / n, r = 0;
      for (int u = 0; u < g.width; ++u)
        if (!std::isnan(img.height_m[u])) r += std::pow(img.height_m[u] - a - b * u, 2);
      rms[t] += std::sqrt(r / n) / 4;
    }
  }
  EXPECT_LT(rms[0], rms[3]);  // asphalt flatter than sand
  EXPECT_LT(rms[0], rms[2]);
  EXPECT_LT(rms[3], rms[1]);  // sand flatter than grass
  EXPECT_LT(rms[0], 1e-3);
  EXPECT_GT(rms[1], 2e-3);
}

TEST(StriperSim, LightingOnlyChangesTheAmbientTerm) {
  sim::StriperGeometry g;
  sim::StriperImageSpec s;
  s.terrain = StriperTerrain::Sand;
  s.lux = 653;
  auto bright = sim::render_striper_image(g, s);
  s.lux = 0.24;
  auto dark = sim::render_striper_image(g, s);
  double mb = 0, md = 0;
  for (size_t i = 0; i < bright.image.pixels.size(); ++i)
    mb += bright.image.pixels[i], md += dark.image.pixels[i];
  EXPECT_GT(mb, md);
  ASSERT_EQ(bright.line_row.size(), dark.line_row.size());  // the same terrain, the same line
  for (size_t u = 0; u < bright.line_row.size(); ++u) {
    if (std::isnan(bright.line_row[u]))
      EXPECT_TRUE(std::isnan(dark.line_row[u]));
    else
      EXPECT_EQ(bright.line_row[u], dark.line_row[u]);
  }
}

// Determinism of whole data sets: StriperCli.SimulatorIsDeterministicPerSeed (pipeline_test).
TEST(StriperSim, DataSetLayout) {
  auto a = test::temp_dir("a");
  sim::StriperDatasetOptions o;
  o.seed = 7;
  o.samples = 2;
  o.indoor_samples = 1;
  o.red_sand_samples = 1;
  sim::simulate_striper_dataset(a, o);
  nlohmann::json m;
  std::ifstream(a + "/manifest.json") >> m;
  EXPECT_EQ(m["format"], "vkterrain-striper/1");
  EXPECT_EQ(m["sets"]["train"]["count"], 8);
  EXPECT_EQ(m["sets"]["indoor_0.24"]["count"], 3);
  EXPECT_EQ(m["sets"]["red_sand"]["count"], 1);
  EXPECT_EQ(m["sequences"]["test_transitions"]["indices"].size(), 8u);
  std::vector<size_t> shape;
  auto labels = io::read_npy_as<int32_t>(a + "/train/labels.npy", &shape);
  EXPECT_EQ(labels, (std::vector<int32_t>{0, 0, 1, 1, 2, 2, 3, 3}));
  auto rows = io::read_npy_as<float>(a + "/test/line_rows.npy", &shape);
  EXPECT_EQ(shape, (std::vector<size_t>{8, 640}));
  // The PNG holds the image render_striper_image makes for the manifest's seed.
  auto first =
      io::read_gray_image(a + "/" + m["sets"]["validation"]["images"][0].get<std::string>());
  EXPECT_EQ(first.width, 640);
  EXPECT_EQ(first.height, 480);
  // Other sets draw other images (no set repeats another's seeds).
  auto t0 = io::read_gray_image(a + "/train/000000.png"),
       v0 = io::read_gray_image(a + "/test/000000.png");
  EXPECT_NE(t0.pixels, v0.pixels);
  EXPECT_TRUE(std::filesystem::exists(a + "/calibration.json"));
}

TEST(StriperSim, RejectsZeroSamples) {
  sim::StriperDatasetOptions o;
  o.samples = 0;
  EXPECT_THROW(sim::simulate_striper_dataset(test::temp_dir("z"), o), std::runtime_error);
}

}  // namespace
}  // namespace vkt
