// SPDX-License-Identifier: Apache-2.0
#include "host/spectral/iri.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <numbers>
#include <random>
#include <string>

#include "host/spectral/quarter_car.h"
#include "tests/support/vk_test.h"

namespace vkt::spectral {
namespace {

constexpr double kPi = std::numbers::pi;

UniformProfile sinusoid(double amplitude, double wavelength, double dx, double length) {
  UniformProfile p;
  p.dx = dx;
  for (size_t i = 0; i * dx <= length + 1e-9; ++i)
    p.y.push_back(amplitude * std::sin(2 * kPi * double(i) * dx / wavelength));
  return p;
}

// Steady state of a sinusoid y = A sin(2 pi x / lambda): the slope over the base b has amplitude
// A w sinc(w b / 2), w = 2 pi / lambda; the stroke |zs - zu| of the slope-driven car is that times
// |H| at f = v / lambda, and the mean of a rectified sine is 2 / pi of its amplitude.
double sinusoid_iri(double amplitude, double wavelength, double base) {
  const double w = 2 * kPi / wavelength, u = w * base / 2;
  const double slope = amplitude * w * std::sin(u) / u;
  const double f = (80 / 3.6) / wavelength;
  return 1000.0 * 2 / kPi * slope * std::abs(suspension_stroke_response(QuarterCar{}, f));
}

TEST(Iri, SinusoidMatchesTheClosedForm) {
  for (double wavelength : {2.5, 5.0, 12.5, 25.0}) {
    // dx divides the wavelength and the base; the last segments are past the start's transient.
    UniformProfile p = sinusoid(0.002, wavelength, 0.05, 400);
    IriOptions o;
    o.segment_m = 50;
    IriResult r = iri_cpu(p, o);
    ASSERT_EQ(r.segments.size(), 7u);
    const double expect = sinusoid_iri(0.002, wavelength, 0.25);
    for (size_t j = 4; j < r.segments.size(); ++j)
      EXPECT_NEAR(r.segments[j].iri_m_per_km, expect, 2e-3 * expect)
          << "wavelength " << wavelength << " segment " << j;
  }
}

// 001's forward model (RK4 on the road height, linear between samples) driven by the
// moving-averaged profile, whose slope is piecewise constant: the same input the IRI's exact
// discretisation holds over each step. Its stroke velocity / v is the IRI's slope stroke.
TEST(Iri, AgreesWithTheForwardQuarterCar) {
  std::mt19937 rng(7);
  std::normal_distribution<double> step(0, 0.002);
  UniformProfile p;
  p.dx = 0.1;
  double h = 0;
  for (int i = 0; i < 1500; ++i) p.y.push_back(h += step(rng));
  IriOptions o;
  o.segment_m = 20;
  const IriResult r = iri_cpu(p, o);
  const uint32_t k = r.base_samples, i11 = r.lead_in_samples;
  std::vector<double> road(p.y.size() - k + 1);
  for (size_t i = 0; i < road.size(); ++i) {
    for (uint32_t j = 0; j < k; ++j) road[i] += p.y[i + j] / k;
  }
  const double v = 80 / 3.6, s0 = (p.y[i11] - p.y[0]) / (i11 * p.dx);
  auto states =
      quarter_car_states(QuarterCar{}, road, v / p.dx, {road[0], s0 * v, road[0], s0 * v});
  double sum = 0;
  for (size_t i = 1; i < states.size(); ++i) sum += std::fabs(states[i][1] - states[i][3]) / v;
  const double forward = 1000.0 * sum / double(states.size() - 1);
  EXPECT_NEAR(r.iri_m_per_km, forward, 1e-5 * forward);
}

TEST(Iri, BadProfilesGetOneClearError) {
  std::vector<double> x{0, 1, 2, 3}, y{0, 0, 0, 0};
  auto message = [](auto&& f) {
    try {
      f();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  std::vector<double> unsorted{0, 2, 1, 3}, nan_y{0, NAN, 0, 0};
  EXPECT_NE(message([&] { make_uniform_profile(unsorted, y); }).find("not strictly increasing"),
            std::string::npos);
  EXPECT_NE(message([&] { make_uniform_profile(x, nan_y); }).find("row 2 is not finite"),
            std::string::npos);
  UniformProfile shortp = sinusoid(0.001, 5, 0.25, 30);
  IriOptions o;
  o.segment_m = 20;  // 30 m < 11 m + 20 m
  EXPECT_NE(message([&] { iri_cpu(shortp, o); }).find("shorter than the 11 m lead-in"),
            std::string::npos);
  o.segment_m = 19;
  EXPECT_NO_THROW(iri_cpu(shortp, o));
}

TEST(Iri, IrregularSpacingIsResampledAndSaysHow) {
  std::vector<double> x, y;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> gap(0.05, 0.3);
  for (double t = 0; t < 200; t += gap(rng)) {
    x.push_back(t);
    y.push_back(0.002 * std::sin(2 * kPi * t / 5));
  }
  UniformProfile p = make_uniform_profile(x, y);
  EXPECT_TRUE(p.resampled);
  EXPECT_NE(p.method.find("three-point"), std::string::npos);
  EXPECT_LE(p.dx, 0.25);
  UniformProfile regular = sinusoid(0.002, 5, p.dx, 200);
  IriOptions o;
  o.segment_m = 20;
  EXPECT_NEAR(iri_cpu(p, o).iri_m_per_km, iri_cpu(regular, o).iri_m_per_km,
              0.02 * iri_cpu(regular, o).iri_m_per_km);
}

class IriVulkan : public test::VulkanTest {};

TEST_F(IriVulkan, BatchMatchesTheCpuReference) {
  for (auto [rows, length, dx] : {std::tuple{37u, 301u, 0.1}, std::tuple{130u, 1000u, 0.05}}) {
    std::vector<float> steps = test::random_floats(size_t(rows) * length, rows, -0.003f, 0.003f);
    std::vector<float> profiles(steps.size());
    for (uint32_t r = 0; r < rows; ++r) {
      float h = 0;
      for (uint32_t i = 0; i < length; ++i) profiles[r * length + i] = h += steps[r * length + i];
    }
    IriOptions o;
    o.segment_m = 5;
    auto cpu = iri_batch_cpu(profiles, length, dx, o);
    auto gpu = iri_batch_vulkan(ctx(), profiles, length, dx, o);
    ASSERT_EQ(cpu.size(), gpu.size());
    EXPECT_LT(test::normwise_relative_error(gpu, cpu), 1e-4);
    for (size_t i = 0; i < cpu.size(); ++i)
      ASSERT_NEAR(gpu[i], cpu[i], 1e-3 * cpu[i] + 1e-6) << "output " << i;
  }
}

// The measured profile of ../shared/data/real/road_profile_iri (VKTERRAIN_DATA_DIR overrides
// the folder that holds real/).
std::string data_dir() {
  if (const char* d = std::getenv("VKTERRAIN_DATA_DIR")) return d;
  const char* src = std::getenv("VKT_SOURCE_DIR");
  return std::string(src ? src : ".") + "/../shared/data";
}

double file_iri(const std::string& path) {
  std::vector<double> x, y;
  read_profile(path, x, y);
  return iri_cpu(make_uniform_profile(x, y)).iri_m_per_km;
}

TEST(IriRealProfile, EqualsTheIndependentPythonReference) {
  const std::string dir = data_dir() + "/real/road_profile_iri";
  if (!std::filesystem::exists(dir + "/profile_1.txt"))
    GTEST_SKIP() << dir << " is absent (the measured road profile)";
  if (!std::filesystem::exists("/usr/bin/python3"))
    GTEST_SKIP() << "/usr/bin/python3 is absent (runs the independent reference)";
  const char* src = std::getenv("VKT_SOURCE_DIR");
  const std::string cmd = "/usr/bin/python3 " + std::string(src ? src : ".") +
                          "/tests/spectral/iri_reference.py " + dir + "/profile_1.txt";
  FILE* pipe = popen(cmd.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string out;
  char buf[256];
  while (fgets(buf, sizeof buf, pipe)) out += buf;
  const int rc = pclose(pipe);
  if (rc != 0 && out.empty()) GTEST_SKIP() << "the Python reference did not run (NumPy absent?)";
  const double reference = nlohmann::json::parse(out).at("iri_m_per_km").get<double>();
  const double ours = file_iri(dir + "/profile_1.txt");
  EXPECT_NEAR(ours, reference, 0.01 * reference);
  EXPECT_NEAR(ours, 3.3, 0.3);  // the source's own figure, "about 3.3 m/km"
  const double irregular = file_iri(dir + "/profile_2.txt");
  EXPECT_NEAR(irregular, ours, 0.03 * ours);
}

}  // namespace
}  // namespace vkt::spectral
