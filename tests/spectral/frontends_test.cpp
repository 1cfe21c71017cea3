// SPDX-License-Identifier: Apache-2.0
// Signal front-ends: ISO 8608 synthesis, the quarter car (forward, inverse, round trip through
// the whole road-profile chain of 001 Sec. 2.1), speed to displacement, lateral laser profiles.
#include <cmath>
#include <functional>
#include <numbers>

#include <gtest/gtest.h>

#include "host/spectral/iso8608.h"
#include "host/spectral/lateral.h"
#include "host/spectral/quarter_car.h"
#include "host/spectral/road_profile.h"
#include "host/spectral/spectrum.h"

namespace vkt::spectral {
namespace {

using std::numbers::pi;

TEST(Iso8608, ClassLevelsAndSlope) {
  EXPECT_DOUBLE_EQ(iso8608_class('A').gd_n0, 16e-6);
  EXPECT_DOUBLE_EQ(iso8608_class('c').gd_n0, 256e-6);
  EXPECT_DOUBLE_EQ(iso8608_class('H').gd_n0, 262144e-6);
  EXPECT_THROW(iso8608_class('I'), std::invalid_argument);
  EXPECT_THROW(road_preset("ice"), std::invalid_argument);
  RoadSpec b = iso8608_class('B');
  EXPECT_DOUBLE_EQ(road_psd(b, 0.1), 64e-6);
  EXPECT_NEAR(road_psd(b, 1.0), 64e-6 / 100, 1e-18);  // waviness 2
  EXPECT_GT(road_psd(road_preset("gravel"), 20), 10 * road_psd(iso8608_class('C'), 20));  // texture
}

TEST(Iso8608, PeriodogramOfTheRoadIsTheModel) {
  RoadSpec spec = road_preset("grass");
  const double dx = 0.01;
  const size_t n = 4096;
  auto road = synthesize_road(spec, double(n) * dx, dx, 42);
  ASSERT_EQ(road.size(), n);
  std::vector<float> rf(road.begin(), road.end());
  SpectrumOptions o{dx, Detrend::None, Window::None, Scaling::Density};
  auto P = spectrum_cpu(rf, n, o);
  const double df = 1.0 / (n * dx);
  for (size_t k = 1; k < n / 2; ++k) {
    EXPECT_NEAR(P[k], road_psd(spec, k * df), 1e-5 * road_psd(spec, k * df))
        << "bin " << k;  // float input
  }
}

TEST(Iso8608, SeededAndReproducible) {
  RoadSpec spec = iso8608_class('C');
  auto a = synthesize_road(spec, 50, 0.01, 7), b = synthesize_road(spec, 50, 0.01, 7);
  auto c = synthesize_road(spec, 50, 0.01, 8);
  EXPECT_EQ(a.size(), 5000u);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  EXPECT_THROW(synthesize_road(spec, 50, 0, 1), std::invalid_argument);
  EXPECT_THROW(synthesize_road(spec, NAN, 0.01, 1), std::invalid_argument);
}

TEST(QuarterCar, ForwardMatchesTheTransferFunctionOnASinusoid) {
  QuarterCar car;
  const double rate = 1000, amp = 0.01;
  for (double f : {0.8, 1.3, 5.0, 11.0, 40.0}) {
    std::vector<double> road(20000);
    for (size_t i = 0; i < road.size(); ++i) road[i] = amp * std::sin(2 * pi * f * i / rate);
    auto a = quarter_car_forward(car, road, rate);
    // Steady state (after 10 s): amplitude |H(f)| amp.
    double peak = 0;
    for (size_t i = 10000; i < a.size(); ++i) peak = std::max(peak, std::abs(a[i]));
    double expect = std::abs(body_acceleration_response(car, f)) * amp;
    EXPECT_NEAR(peak, expect, 0.01 * expect) << f << " Hz";
  }
  // The golden car's body resonance is near 1.3 Hz (sqrt(63.3 * 653 / 716) / 2 pi).
  EXPECT_GT(std::abs(body_acceleration_response(car, 1.2)),
            std::abs(body_acceleration_response(car, 0.4)));
}

TEST(QuarterCar, InverseUndoesForward) {
  QuarterCar car{70, 600, 5, 0.12};  // configurable: not the golden car
  const double rate = 500;
  std::vector<double> road(6000);
  for (size_t i = 0; i < road.size(); ++i) {
    double t = i / rate;
    road[i] = 0.01 * std::sin(2 * pi * 3 * t) + 0.004 * std::sin(2 * pi * 17 * t + 1);
  }
  auto back = quarter_car_inverse(car, quarter_car_forward(car, road, rate), rate, 1.0);
  double num = 0, den = 0;
  for (size_t i = 1000; i < 5000; ++i)
    num += std::pow(back[i] - road[i], 2), den += road[i] * road[i];
  EXPECT_LT(std::sqrt(num / den), 0.02);
}

TEST(QuarterCar, RejectsBadInput) {
  QuarterCar car;
  std::vector<double> ok(100, 0.0), bad = ok;
  bad[5] = NAN;
  EXPECT_THROW(quarter_car_forward(car, bad, 100), std::invalid_argument);
  EXPECT_THROW(quarter_car_inverse(car, bad, 100), std::invalid_argument);
  EXPECT_THROW(quarter_car_inverse(car, ok, 0), std::invalid_argument);
  EXPECT_THROW(quarter_car_inverse(car, std::vector<double>{}, 100), std::invalid_argument);
  EXPECT_THROW(quarter_car_forward(QuarterCar{-1, 653, 6, 0.15}, ok, 100), std::invalid_argument);
}

TEST(RoadProfile, LowpassAndDisplacement) {
  std::vector<double> c(50, 3.0);
  for (double v : lowpass_zero_phase(c, 10, 1)) EXPECT_NEAR(v, 3.0, 1e-12);
  std::vector<double> s(200);
  for (size_t i = 0; i < s.size(); ++i) s[i] = std::sin(2 * pi * 4 * i / 10.0);
  auto f = lowpass_zero_phase(s, 10, 1);
  for (size_t i = 50; i < 150; ++i) EXPECT_LT(std::abs(f[i]), 0.02);
  // Constant 12 m/s (sign ignored) for 10 s: x = 12 t at the 100 Hz sensor instants.
  auto x = displacement(std::vector<double>(101, -12.0), 10, 1000, 100);
  EXPECT_NEAR(x[999], 12 * 9.99, 1e-9);
  // A stop: x stays put and resampling keeps the height.
  auto y =
      resample_uniform(std::vector<double>{0, 1, 1, 2}, std::vector<double>{0, 1, 5, 6}, 0, 0.5, 5);
  EXPECT_DOUBLE_EQ(y[0], 0.0);
  EXPECT_DOUBLE_EQ(y[2], 5.0);
  EXPECT_DOUBLE_EQ(y[4], 6.0);
  // The cubic reproduces a line exactly on non-uniform samples.
  std::vector<double> xs, ys;
  for (int k = 0; k < 20; ++k) xs.push_back(k * 0.37 + 0.01 * (k % 3)), ys.push_back(2 - xs.back());
  auto lin = resample_uniform(xs, ys, 0.5, 0.1, 50);
  for (size_t j = 0; j < lin.size(); ++j) EXPECT_NEAR(lin[j], 2 - (0.5 + 0.1 * j), 1e-12);
}

// Mean PSD over segments on the 0.5:20:0.5 grid.
std::vector<double> mean_binned_psd(std::span<const float> segs, size_t samples, double dx) {
  auto b = bin_spectrum_cpu(spectrum_cpu(segs, samples, {dx}), samples, dx,
                            BinGrid::parse("0.5:20:0.5"));
  const size_t bands = b.size() / (segs.size() / samples);
  std::vector<double> mean(bands, 0.0);
  for (size_t i = 0; i < b.size(); ++i) mean[i % bands] += b[i] / double(segs.size() / samples);
  return mean;
}

void round_trip(const std::function<double(double)>& speed_of_t, double tolerance) {
  // Road, then the car driven over it at speed v(t): accelerometer at 2 kHz, GPS speed at 10 Hz.
  const double rate = 2000, duration = 24, road_dx = 0.002;
  RoadSpec spec = road_preset("gravel");
  // Band-limited below both spatial Nyquist frequencies (100 cycles/m for 2 kHz at 10 m/s, 128
  // for the 1024-sample segments): otherwise truth and recovery alias differently.
  spec.n_max = 60;
  auto road = synthesize_road(spec, 400, road_dx, 2024);
  std::vector<double> road_x(road.size());
  for (size_t i = 0; i < road.size(); ++i) road_x[i] = double(i) * road_dx;
  // The car is simulated at 4x the accelerometer's rate (its road input is piecewise linear
  // between simulation samples: at 2 kHz that alone would cost 6 % of the power at 20 cycles/m).
  const size_t sim = 4, n = size_t(duration * rate) * sim;
  const double sim_rate = rate * sim;
  std::vector<double> x_true(n, 0.0), speed(size_t(duration * 10) + 1);
  for (size_t j = 1; j < n; ++j) {
    x_true[j] = x_true[j - 1] +
                0.5 * (speed_of_t((j - 1) / sim_rate) + speed_of_t(j / sim_rate)) / sim_rate;
  }
  for (size_t i = 0; i < speed.size(); ++i) speed[i] = speed_of_t(i / 10.0);
  std::vector<double> under_wheel(n);
  for (size_t j = 0; j < n; ++j) {  // the road is uniform: interpolate directly
    double u = x_true[j] / road_dx;
    size_t i = size_t(u);
    under_wheel[j] = road[i] + (u - double(i)) * (road[i + 1] - road[i]);
  }
  auto accel_fine = quarter_car_forward(QuarterCar{}, under_wheel, sim_rate, 2);
  std::vector<double> accel;
  for (size_t j = 0; j < n; j += sim) accel.push_back(accel_fine[j]);

  RoadProfileOptions o;
  o.samples_per_segment = 1024;
  auto segs = road_profile_segments(accel, rate, speed, 10, o);
  ASSERT_GE(segs.count, 40u);
  // The true road on the same 4 m segments.
  auto truth = resample_uniform(road_x, road, 0, segs.dx, segs.count * segs.samples);
  std::vector<float> truth_f(truth.begin(), truth.end());
  auto got = mean_binned_psd(segs.heights, segs.samples, segs.dx);
  auto want = mean_binned_psd(truth_f, segs.samples, segs.dx);
  double worst = 0;
  for (size_t b = 0; b < got.size(); ++b) {
    EXPECT_NEAR(got[b] / want[b], 1.0, tolerance) << "band " << 0.5 + 0.5 * b << " cycles/m";
    worst = std::max(worst, std::abs(got[b] / want[b] - 1.0));
  }
  std::printf("round trip: %zu segments, worst band deviation %.1f %%\n", segs.count, 100 * worst);
}

TEST(RoadProfile, RoundTripRecoversTheRoadPsdAtConstantSpeed) {
  round_trip([](double) { return 10.0; }, 0.10);
}

// 7-13 m/s: the 10 Hz speed, low-passed, taken nearest-neighbour and integrated.
TEST(RoadProfile, RoundTripRecoversTheRoadPsdAtVaryingSpeed) {
  round_trip([](double t) { return 10.0 + 3.0 * std::sin(2 * pi * t / 12.0); }, 0.10);
}

TEST(RoadProfile, RejectsBadInput) {
  std::vector<double> a(4000, 0.0), v(50, 10.0);
  EXPECT_THROW(road_profile_segments({}, 1000, v, 10), std::invalid_argument);
  EXPECT_THROW(road_profile_segments(a, 1000, {}, 10), std::invalid_argument);
  auto vn = v;
  vn[3] = INFINITY;
  EXPECT_THROW(road_profile_segments(a, 1000, vn, 10), std::invalid_argument);
  EXPECT_THROW(road_profile_segments(a, -5, v, 10), std::invalid_argument);
  std::vector<double> slow(50, 0.1);  // 0.4 m in 4 s: no whole segment
  EXPECT_THROW(road_profile_segments(a, 1000, slow, 10), std::invalid_argument);
  EXPECT_THROW(road_profile_segments(a, 1000, std::vector<double>(20, 10.0), 10),
               std::invalid_argument);                         // 2 s of 4
  EXPECT_EQ(road_profile_segments(a, 1000, v, 10).count, 9u);  // 39.99 m to the last sample
}

TEST(Lateral, FlatFloorIsZeroAndTiltIsAccountedFor) {
  for (double tilt : {0.0, 0.4}) {
    ScanGeometry g;
    g.tilt_rad = tilt;
    std::vector<double> angles, ranges;
    for (int i = -270; i <= 270; ++i) {  // 270 degrees at 0.5 degrees: 541 beams
      double th = i * 0.5 * pi / 180;
      angles.push_back(th);
      // A flat floor H below the scanner; beyond 80 degrees no return.
      ranges.push_back(std::abs(th) < 80 * pi / 180 ? g.height_m / (std::cos(th) * std::cos(tilt))
                                                    : 0.0);
    }
    auto p = lateral_profile(ranges, angles, g);
    ASSERT_EQ(p.size(), 64u);
    for (double z : p) EXPECT_NEAR(z, 0.0, 1e-12);
    auto pts = lateral_points(ranges, angles, g);
    for (double x : pts.x) EXPECT_LE(std::abs(x), 0.65);
  }
}

TEST(Lateral, ABumpAppearsWhereItIs) {
  ScanGeometry g;
  std::vector<double> angles, ranges;
  for (int i = -300; i <= 300; ++i) {
    double th = i * 0.1 * pi / 180;
    double x = g.height_m * std::tan(th);
    double bump = x > 0.2 && x < 0.4 ? 0.05 : 0.0;  // 5 cm kerb-like step
    angles.push_back(th);
    ranges.push_back((g.height_m - bump) / std::cos(th));
  }
  auto p = lateral_profile(ranges, angles, g);
  double dx = g.dx();
  for (size_t j = 0; j < p.size(); ++j) {
    double x = -0.65 + (j + 0.5) * dx;
    if (x > 0.23 && x < 0.37) {
      EXPECT_NEAR(p[j], 0.05, 1e-9) << x;
    } else if (x < 0.15 || x > 0.45) {
      EXPECT_NEAR(p[j], 0.0, 1e-9) << x;
    }
  }
}

TEST(Lateral, RejectsBadScans) {
  ScanGeometry g;
  std::vector<double> angles{-0.1, 0.0, 0.1}, ranges{2.2, 2.2, 2.2};
  EXPECT_THROW(lateral_profile(ranges, std::vector<double>{0.0, 0.1}, g), std::invalid_argument);
  EXPECT_THROW(lateral_profile(std::vector<double>{NAN, 0, -1}, angles, g), std::invalid_argument);
  EXPECT_THROW(lateral_profiles(ranges, 2, angles, g), std::invalid_argument);
  ScanGeometry bad = g;
  bad.roi_m = 0;
  EXPECT_THROW(lateral_profile(ranges, angles, bad), std::invalid_argument);
  auto two = lateral_profiles(std::vector<double>{2.2, 2.2, 2.2, 2.0, 2.0, 2.0}, 3, angles, g);
  EXPECT_EQ(two.size(), 128u);
}

}  // namespace
}  // namespace vkt::spectral
