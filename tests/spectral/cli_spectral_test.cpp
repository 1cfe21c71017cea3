// SPDX-License-Identifier: Apache-2.0
// The spectral commands end to end, as a user runs them: results against the library's CPU
// reference, and one clear error line for each kind of bad input.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "host/io/npy.h"
#include "host/spectral/iso8608.h"
#include "host/spectral/quarter_car.h"
#include "host/spectral/spectrum.h"
#include "tests/support/vk_test.h"

namespace vkt::spectral {
namespace {

using test::run_vkterrain;

void expect_one_error_line(const test::CommandResult& r, const std::string& needle) {
  EXPECT_NE(r.exit_code, 0);
  auto l = test::lines(r.err);
  ASSERT_EQ(l.size(), 1u) << r.err;
  EXPECT_EQ(l[0].rfind("vkterrain: error: ", 0), 0u) << l[0];
  EXPECT_NE(l[0].find(needle), std::string::npos) << l[0];
}

TEST(CliPsd, MatchesTheReferenceOnBothBackends) {
  std::string dir = test::temp_dir("cli_psd");
  const size_t n = 6, L = 256;
  auto x = test::random_floats(n * L, 3);
  io::write_npy<float>(dir + "/x.npy", x, {n, L});
  SpectrumOptions o{0.01, Detrend::Linear, Window::Hann, Scaling::Density};
  auto ref = bin_spectrum_cpu(spectrum_cpu(x, L, o), L, 0.01, BinGrid::parse("0:50:0.5"));
  for (const char* backend : {"vulkan", "cpu"}) {
    auto r = run_vkterrain(std::string("features psd --input ") + dir +
                           "/x.npy --dx 0.01 --window hann "
                           "--bins 0:50:0.5 --json --profile --backend " +
                           backend + " --out " + dir + "/p.npy");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["backend"], backend);
    EXPECT_EQ(j["columns"], 100);
    EXPECT_TRUE(j.contains("passes"));
    std::vector<size_t> shape;
    auto p = io::read_npy_as<float>(dir + "/p.npy", &shape);
    EXPECT_EQ(shape, (std::vector<size_t>{n, 100}));
    EXPECT_LT(test::normwise_relative_error(p, ref), 1e-5) << backend;
  }
  // Without --bins: N x (L/2+1); magnitude scaling.
  auto r = run_vkterrain("features psd --input " + dir +
                         "/x.npy --dx 0.01 --scaling magnitude --out " + dir + "/m.npy");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::vector<size_t> shape;
  auto m = io::read_npy_as<float>(dir + "/m.npy", &shape);
  EXPECT_EQ(shape, (std::vector<size_t>{n, L / 2 + 1}));
  EXPECT_LT(test::normwise_relative_error(
                m, spectrum_cpu(x, L, {0.01, Detrend::Linear, Window::None, Scaling::Magnitude})),
            1e-5);
}

TEST(CliPsd, NonPowerOfTwoLengthsRunOnTheCpu) {
  std::string dir = test::temp_dir("cli_psd_odd");
  auto x = test::random_floats(3 * 65, 4);
  io::write_npy<float>(dir + "/x.npy", x, {3, 65});
  auto r = run_vkterrain("features psd --input " + dir + "/x.npy --dx 0.02 --json --out " + dir +
                         "/p.npy");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["columns"], 33);
  auto p = io::read_npy_as<float>(dir + "/p.npy", nullptr);
  EXPECT_LT(test::normwise_relative_error(p, spectrum_cpu(x, 65, {0.02})), 1e-6);
  r = run_vkterrain("features psd --backend vulkan --input " + dir + "/x.npy --dx 0.02 --out " +
                    dir + "/p.npy");
  expect_one_error_line(r, "power of two");
}

TEST(CliPsd, BadInputGetsOneClearLine) {
  std::string dir = test::temp_dir("cli_psd_bad");
  auto x = test::random_floats(64, 5);
  io::write_npy<float>(dir + "/ok.npy", x, {2, 32});
  auto nan = x;
  nan[40] = NAN;
  io::write_npy<float>(dir + "/nan.npy", nan, {2, 32});
  io::write_npy<int32_t>(dir + "/int.npy", std::vector<int32_t>(64, 1), {2, 32});
  io::write_npy<float>(dir + "/3d.npy", x, {2, 2, 16});
  io::write_npy<float>(dir + "/empty.npy", std::vector<float>{}, {0, 32});
  {
    auto bytes = io::read_file_bytes(dir + "/ok.npy");
    bytes.resize(bytes.size() - 10);
    io::write_file_bytes(dir + "/trunc.npy", bytes);
  }
  std::string out = " --out " + dir + "/p.npy";
  expect_one_error_line(run_vkterrain("features psd --input " + dir + "/nan.npy --dx 1" + out),
                        "row 1, column 8 is not finite");
  expect_one_error_line(run_vkterrain("features psd --input " + dir + "/int.npy --dx 1" + out),
                        "float32 or float64");
  expect_one_error_line(run_vkterrain("features psd --input " + dir + "/3d.npy --dx 1" + out),
                        "3-D");
  expect_one_error_line(run_vkterrain("features psd --input " + dir + "/empty.npy --dx 1" + out),
                        "empty");
  expect_one_error_line(run_vkterrain("features psd --input " + dir + "/trunc.npy --dx 1" + out),
                        "trunc.npy");
  expect_one_error_line(run_vkterrain("features psd --input " + dir + "/missing.npy --dx 1" + out),
                        "missing.npy");
  expect_one_error_line(run_vkterrain("features psd --input " + dir + "/ok.npy --dx 0" + out),
                        "--dx");
  expect_one_error_line(
      run_vkterrain("features psd --input " + dir + "/ok.npy --dx 1 --bins 0:1" + out), "grid");
  expect_one_error_line(
      run_vkterrain("features psd --input " + dir + "/ok.npy --dx 1 --bins 5:1:0.5" + out), "grid");
  expect_one_error_line(
      run_vkterrain("features psd --input " + dir + "/ok.npy --dx 1 --window kaiser" + out),
      "window");
  expect_one_error_line(
      run_vkterrain("features psd --input " + dir + "/ok.npy --dx 1 --frobnicate" + out),
      "frobnicate");
}

TEST(CliRoadProfile, SimulatedDriveGivesSegmentsAndTheRoadPsd) {
  std::string dir = test::temp_dir("cli_road");
  auto r = run_vkterrain(
      "simulate road --surface gravel --length 200 --dx 0.0025 --max-frequency 60 --seed 9 --json "
      "--out " +
      dir + "/road.npy");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto road = io::read_npy_as<double>(dir + "/road.npy", nullptr);
  ASSERT_EQ(road.size(), 80000u);
  // 8 m/s, accelerometer at 3.2 kHz: one road sample per accelerometer sample.
  auto accel = quarter_car_forward(QuarterCar{}, road, 3200);
  io::write_npy<double>(dir + "/acc.npy", accel, {accel.size()});
  io::write_npy<double>(dir + "/v.npy", std::vector<double>(260, 8.0), {260});
  r = run_vkterrain("features road-profile --accel " + dir + "/acc.npy --rate 3200 --speed " + dir +
                    "/v.npy --speed-rate 10 --samples 512 --json --out " + dir + "/y.npy");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["segments"], 49);  // 199.9975 m driven
  EXPECT_DOUBLE_EQ(j["dx"].get<double>(), 4.0 / 512);
  std::vector<size_t> shape;
  auto y = io::read_npy_as<float>(dir + "/y.npy", &shape);
  EXPECT_EQ(shape, (std::vector<size_t>{49, 512}));
  // Then the PSD of the segments on the GPU.
  r = run_vkterrain("features psd --input " + dir + "/y.npy --dx 0.0078125 --bins 0:64:0.5 --out " +
                    dir + "/p.npy");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto p = io::read_npy_as<float>(dir + "/p.npy", &shape);
  EXPECT_EQ(shape, (std::vector<size_t>{49, 128}));
  // Bad input.
  io::write_npy<double>(dir + "/short.npy", std::vector<double>(2, 8.0), {2});
  expect_one_error_line(
      run_vkterrain("features road-profile --accel " + dir + "/acc.npy --rate 3200 --speed " + dir +
                    "/short.npy --out " + dir + "/y.npy"),
      "the speed covers 0.2");
  io::write_npy<double>(dir + "/slow.npy", std::vector<double>(260, 0.1), {260});
  expect_one_error_line(
      run_vkterrain("features road-profile --accel " + dir + "/acc.npy --rate 3200 --speed " + dir +
                    "/slow.npy --out " + dir + "/y.npy"),
      "less than one segment");
  expect_one_error_line(
      run_vkterrain("features road-profile --accel " + dir + "/acc.npy --rate 3200 --speed " + dir +
                    "/v.npy --car 1,2,3 --out " + dir + "/y.npy"),
      "--car");
  expect_one_error_line(
      run_vkterrain("features road-profile --accel " + dir + "/y.npy --rate 3200 --speed " + dir +
                    "/v.npy --out " + dir + "/z.npy"),
      "1-D");
}

TEST(CliLateral, FlatScansAreFlat) {
  std::string dir = test::temp_dir("cli_lateral");
  std::vector<double> angles, ranges;
  for (int i = -270; i <= 270; ++i) angles.push_back(i * 0.5 * std::numbers::pi / 180);
  for (int s = 0; s < 3; ++s) {
    for (double th : angles)
      ranges.push_back(std::abs(th) < 1.2 ? (2.2 - 0.01 * s) / std::cos(th) : NAN);
  }
  io::write_npy<double>(dir + "/r.npy", ranges, {3, angles.size()});
  io::write_npy<double>(dir + "/a.npy", angles, {angles.size()});
  auto r = run_vkterrain("features lateral --ranges " + dir + "/r.npy --angles " + dir +
                         "/a.npy --json --out " + dir + "/z.npy");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::vector<size_t> shape;
  auto z = io::read_npy_as<float>(dir + "/z.npy", &shape);
  EXPECT_EQ(shape, (std::vector<size_t>{3, 64}));
  for (size_t i = 0; i < z.size(); ++i) EXPECT_NEAR(z[i], 0.01 * double(i / 64), 1e-6);
  io::write_npy<double>(dir + "/a2.npy", std::vector<double>(5, 0.0), {5});
  expect_one_error_line(run_vkterrain("features lateral --ranges " + dir + "/r.npy --angles " +
                                      dir + "/a2.npy --out " + dir + "/z.npy"),
                        "beam angles");
}

}  // namespace
}  // namespace vkt::spectral
