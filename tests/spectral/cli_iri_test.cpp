// SPDX-License-Identifier: Apache-2.0
// features iri, features window and classifier cv end to end: results against the library and
// one clear error line (exit 1) for each kind of bad input.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "host/io/npy.h"
#include "host/spectral/iri.h"
#include "tests/support/vk_test.h"

namespace vkt::spectral {
namespace {

using test::run_vkterrain;

void expect_bad_input(const test::CommandResult& r, const std::string& needle) {
  EXPECT_EQ(r.exit_code, 1);
  auto l = test::lines(r.err);
  ASSERT_EQ(l.size(), 1u) << r.err;
  EXPECT_EQ(l[0].rfind("vkterrain: error: ", 0), 0u) << l[0];
  EXPECT_NE(l[0].find(needle), std::string::npos) << l[0];
}

std::string write_profile(const std::string& path, size_t n, double dx, int bad_row = -1,
                          const char* bad = "") {
  std::ofstream f(path);
  f << "x elevation\n";
  for (size_t i = 0; i < n; ++i) {
    if (int(i) == bad_row) {
      f << bad << "\n";
      continue;
    }
    f << i * dx << " " << 0.002 * std::sin(2 * M_PI * i * dx / 5) << "\n";
  }
  return path;
}

TEST(CliIri, JsonHoldsTheWholeProfileAndItsSegments) {
  const std::string dir = test::temp_dir("cli_iri");
  auto r = run_vkterrain("features iri --profile " + write_profile(dir + "/p.txt", 401, 0.25) +
                         " --segment 20 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  std::vector<double> x, y;
  read_profile(dir + "/p.txt", x, y);
  IriOptions o;
  o.segment_m = 20;
  IriResult ref = iri_cpu(make_uniform_profile(x, y), o);
  EXPECT_DOUBLE_EQ(j.at("iri_m_per_km").get<double>(), ref.iri_m_per_km);
  ASSERT_EQ(j.at("segments").size(), ref.segments.size());
  EXPECT_DOUBLE_EQ(j["segments"][1].at("start_m").get<double>(), 20.0);
  EXPECT_DOUBLE_EQ(j["segments"][1].at("end_m").get<double>(), 40.0);
  EXPECT_EQ(j.at("method").get<std::string>(), "uniform input");
}

TEST(CliIri, BadProfilesGetOneErrorLine) {
  const std::string dir = test::temp_dir("cli_iri_bad");
  expect_bad_input(run_vkterrain("features iri --profile " +
                                 write_profile(dir + "/nan.txt", 401, 0.25, 7, "1.75 nan")),
                   "row 8 is not finite");
  expect_bad_input(run_vkterrain("features iri --profile " +
                                 write_profile(dir + "/unsorted.txt", 401, 0.25, 9, "0.5 0.0")),
                   "not strictly increasing");
  expect_bad_input(run_vkterrain("features iri --profile " +
                                 write_profile(dir + "/short.txt", 100, 0.25) + " --segment 20"),
                   "shorter than the 11 m lead-in plus one 20 m segment");
  expect_bad_input(run_vkterrain("features iri --profile " +
                                 write_profile(dir + "/text.txt", 100, 0.25, 5, "a b")),
                   "line 7 is not two numbers");
  expect_bad_input(run_vkterrain("features iri --profile " + dir + "/absent.txt"), "cannot open");
  EXPECT_EQ(run_vkterrain("features iri").exit_code, 2);
}

TEST(CliIri, BatchRunsOnBothBackends) {
  const std::string dir = test::temp_dir("cli_iri_batch");
  const size_t n = 9, L = 300;
  auto steps = test::random_floats(n * L, 4, -0.002f, 0.002f);
  for (size_t r = 0; r < n; ++r)
    for (size_t i = 1; i < L; ++i) steps[r * L + i] += steps[r * L + i - 1];
  io::write_npy<float>(dir + "/b.npy", steps, {n, L});
  IriOptions o;
  o.segment_m = 5;
  auto ref = iri_batch_cpu(steps, L, 0.1, o);
  for (const char* backend : {"vulkan", "cpu"}) {
    auto r = run_vkterrain("features iri --batch " + dir + "/b.npy --dx 0.1 --segment 5 --out " +
                           dir + "/i.npy --json --backend " + backend);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::vector<size_t> shape;
    auto got = io::read_npy_as<float>(dir + "/i.npy", &shape);
    ASSERT_EQ(got.size(), ref.size());
    EXPECT_LT(test::normwise_relative_error(got, ref), 1e-4) << backend;
  }
}

TEST(CliWindow, ListsFeaturesWritesRowsAndRejectsBadWindows) {
  auto list = run_vkterrain("features window --list");
  ASSERT_EQ(list.exit_code, 0) << list.err;
  for (const char* name : {"std", "peak_to_peak", "skewness", "kurtosis", "max_jerk"})
    EXPECT_NE(list.out.find(std::string(" ") + name + "\n"), std::string::npos) << name;
  EXPECT_EQ(list.out.find("length"), std::string::npos);
  const std::string dir = test::temp_dir("cli_window");
  std::filesystem::create_directories(dir + "/a");
  std::filesystem::create_directories(dir + "/b");
  for (int k = 0; k < 4; ++k) {
    std::ofstream f(dir + (k % 2 ? "/b/" : "/a/") + std::to_string(k) + ".csv");
    f << "acc_z\n";
    for (int i = 0; i < 60 + 30 * k; ++i) f << 9.81 + std::sin(0.3 * i * (1 + k % 2)) << "\n";
  }
  auto r = run_vkterrain("features window --input " + dir + "/a/0.csv " + dir + "/b/1.csv " + dir +
                         "/a/2.csv " + dir + "/b/3.csv --rate 50 --out " + dir +
                         "/F.npy --labels-out " + dir + "/y.npy --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::vector<size_t> shape;
  io::read_npy_as<float>(dir + "/F.npy", &shape);
  EXPECT_EQ(shape, (std::vector<size_t>{4, 49 + 178}));  // PSD, time statistics, patterns
  auto plain = run_vkterrain("features window --no-patterns --input " + dir + "/a/0.csv --out " +
                             dir + "/P.npy");
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  io::read_npy_as<float>(dir + "/P.npy", &shape);
  EXPECT_EQ(shape, (std::vector<size_t>{1, 49}));
  EXPECT_EQ(io::read_npy_as<int32_t>(dir + "/y.npy", nullptr), (std::vector<int32_t>{0, 1, 0, 1}));
  {
    std::ofstream f(dir + "/short.csv");
    f << "acc_z\n1\n2\n3\n";
  }
  expect_bad_input(
      run_vkterrain("features window --input " + dir + "/short.csv --out " + dir + "/G.npy"),
      "short.csv: window: 3 samples, need at least 8");
  expect_bad_input(
      run_vkterrain("classifier cv --features " + dir + "/F.npy --labels " + dir + "/F.npy"),
      "F.npy");
}

}  // namespace
}  // namespace vkt::spectral
