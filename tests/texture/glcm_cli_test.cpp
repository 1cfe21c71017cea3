// SPDX-License-Identifier: Apache-2.0
// `vkterrain features glcm` end to end: output shapes and values against the library, both
// backends, skimage's docstring numbers through the CLI, and one clear line for bad input.
#include <cmath>
#include <fstream>

#include "host/io/image.h"
#include "host/io/npy.h"
#include "host/texture/features.h"
#include "host/texture/glcm.h"
#include "tests/support/vk_test.h"

namespace vkt::texture {
namespace {

std::vector<uint8_t> random_u8(size_t n, uint32_t seed) {
  auto r = test::random_uints(n, seed, 255);
  return std::vector<uint8_t>(r.begin(), r.end());
}

void expect_one_error_line(const test::CommandResult& r, const std::string& needle) {
  EXPECT_NE(r.exit_code, 0) << r.err;
  auto l = test::lines(r.err);
  ASSERT_EQ(l.size(), 1u) << r.err;
  EXPECT_EQ(l[0].rfind("vkterrain: error:", 0), 0u) << l[0];
  EXPECT_NE(l[0].find(needle), std::string::npos) << l[0];
}

TEST(GlcmCli, ListsFeatureNamesInOutputOrder) {
  auto r = test::run_vkterrain("features glcm --list");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto l = test::lines(r.out);
  ASSERT_EQ(l.size(), 20u);
  for (int f = 0; f < 20; ++f) EXPECT_EQ(l[f], feature_names()[f]);
  r = test::run_vkterrain("features glcm --list --features ASM,contrast");
  EXPECT_EQ(test::lines(r.out), (std::vector<std::string>{"ASM", "contrast"}));
}

TEST(GlcmCli, BatchMatchesLibraryOnBothBackends) {
  std::string dir = test::temp_dir("glcm_cli_batch");
  const size_t n = 3, h = 19, w = 22;
  auto raw = random_u8(n * h * w, 71);
  io::write_npy<uint8_t>(dir + "/in.npy", raw, {n, h, w});
  auto batch = quantize_u8(raw, n, int(h), int(w), 32);
  std::vector<int> d = {1, 2};
  std::vector<double> a = {0, 90};
  GlcmOptions o{offsets_from(d, a), true, false};
  auto ref = features_cpu(glcm_cpu(batch, o), 32, paper_conventions());
  std::vector<int> all = parse_features("all");
  for (std::string backend : {"cpu", "vulkan"}) {
    auto r = test::run_vkterrain("features glcm --input " + dir +
                                 "/in.npy --levels 32 --distances 1,2 --angles 0,90 "
                                 "--symmetric --json --backend " +
                                 backend + " --out " + dir + "/" + backend + ".npy");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("\"backend\": \"" + backend + "\""), std::string::npos) << r.out;
    std::vector<size_t> shape;
    auto got = io::read_npy_as<float>(dir + "/" + backend + ".npy", &shape);
    EXPECT_EQ(shape, (std::vector<size_t>{n, 4, 20}));
    auto expect = select_features<double>(ref, all);
    EXPECT_LT(test::normwise_relative_error(got, expect), 1e-5) << backend;
  }
}

TEST(GlcmCli, AverageTilesPngAndFloat) {
  std::string dir = test::temp_dir("glcm_cli_shapes");
  auto raw = random_u8(16 * 20, 5);
  io::write_npy<uint8_t>(dir + "/in.npy", raw, {16, 20});
  auto r = test::run_vkterrain("features glcm --input " + dir +
                               "/in.npy --levels 8 --average --features contrast,energy "
                               "--out " +
                               dir + "/avg.npy");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::vector<size_t> shape;
  io::read_npy_as<float>(dir + "/avg.npy", &shape);
  EXPECT_EQ(shape, (std::vector<size_t>{1, 2}));

  r = test::run_vkterrain("features glcm --input " + dir +
                          "/in.npy --levels 8 --tile 8x10 --offsets 1:0,0:1,2:-1 "
                          "--out " +
                          dir + "/tiles.npy");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto tiles = io::read_npy_as<float>(dir + "/tiles.npy", &shape);
  EXPECT_EQ(shape, (std::vector<size_t>{1, 2, 2, 3, 20}));
  // The second tile (top right) equals the library on that tile alone.
  LevelBatch img = quantize_u8(raw, 1, 16, 20, 8);
  LevelBatch t = tiles_of(img, 8, 10);
  LevelBatch second{1, 8, 10, 8,
                    std::vector<uint8_t>(t.pixels.begin() + 80, t.pixels.begin() + 160)};
  auto f = features_cpu(glcm_cpu(second, GlcmOptions{{{1, 0}, {0, 1}, {2, -1}}, false, false}), 8,
                        paper_conventions());
  for (int k = 0; k < 20; ++k)
    EXPECT_NEAR(tiles[3 * 20 + k], f[k], 1e-4 * (1 + std::abs(f[k]))) << k;

  io::GrayImage png{20, 16, raw};
  io::write_png(dir + "/in.png", png);
  r = test::run_vkterrain("features glcm --input " + dir + "/in.png --levels 8 --out " + dir +
                          "/png.npy");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto from_png = io::read_npy_as<float>(dir + "/png.npy", &shape);
  EXPECT_EQ(shape, (std::vector<size_t>{1, 4, 20}));

  std::vector<float> fl(16 * 20);
  for (size_t k = 0; k < fl.size(); ++k)
    fl[k] = (raw[k] + 0.5f) / 256.0f;  // same levels as the uint8 image
  io::write_npy<float>(dir + "/in_f.npy", fl, {1, 16, 20});
  r = test::run_vkterrain("features glcm --input " + dir + "/in_f.npy --levels 8 --out " + dir +
                          "/f.npy");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(io::read_npy_as<float>(dir + "/f.npy", &shape), from_png);
}

TEST(GlcmCli, SkimageConventionReproducesGraycoprops) {
  // skimage's docstring image, fed as grey levels (--quantized), symmetric and normed.
  std::string dir = test::temp_dir("glcm_cli_skimage");
  std::vector<uint8_t> img = {0, 0, 1, 1, 0, 0, 1, 1, 0, 2, 2, 2, 2, 2, 3, 3};
  io::write_npy<uint8_t>(dir + "/img.npy", img, {4, 4});
  auto r = test::run_vkterrain(
      "features glcm --input " + dir +
      "/img.npy --quantized --levels 4 --distances 1,2 "
      "--angles 0,90 --symmetric --convention skimage "
      "--features contrast,dissimilarity,homogeneity,energy,correlation,ASM --out " +
      dir + "/p.npy");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::vector<size_t> shape;
  auto p = io::read_npy_as<float>(dir + "/p.npy", &shape);
  ASSERT_EQ(shape, (std::vector<size_t>{1, 4, 6}));
  const double contrast[4] = {0.58333333, 1.0, 1.25, 2.75};  // graycoprops docstring
  for (int m = 0; m < 4; ++m) EXPECT_NEAR(p[m * 6], contrast[m], 1e-5);
  // d = 1, angle 0, hand-computed (glcm_cpu_test.cpp): dissimilarity .. ASM.
  const double row0[6] = {0.5833333333333333,  0.4166666666666667, 0.8083333333333335,
                          0.38188130791298663, 0.7195325542570953, 0.14583333333333331};
  for (int k = 0; k < 6; ++k) EXPECT_NEAR(p[k], row0[k], 1e-5) << k;
}

TEST(GlcmCli, BadInputGetsOneLine) {
  std::string dir = test::temp_dir("glcm_cli_bad");
  auto raw = random_u8(2 * 8 * 8, 9);
  io::write_npy<uint8_t>(dir + "/ok.npy", raw, {2, 8, 8});
  io::write_npy<uint8_t>(dir + "/4d.npy", raw, {2, 2, 4, 8});
  std::vector<int32_t> ints(64, 1);
  io::write_npy<int32_t>(dir + "/int.npy", ints, {8, 8});
  std::vector<float> fl(64, 0.5f);
  fl[10] = std::nanf("");
  io::write_npy<float>(dir + "/nan.npy", fl, {8, 8});
  fl[10] = 1.5f;
  io::write_npy<float>(dir + "/range.npy", fl, {8, 8});
  {
    std::ifstream in(dir + "/ok.npy", std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), {});
    std::ofstream(dir + "/trunc.npy", std::ios::binary) << bytes.substr(0, bytes.size() - 10);
  }
  const std::string ok = " --out " + dir + "/o.npy";
  std::string eighty = "1:0";
  for (int k = 1; k < 80; ++k) eighty += ",1:0";
  struct Bad {
    std::string args, needle;
  };
  const std::vector<Bad> cases = {
      {"--input " + dir + "/ok.npy --levels 1" + ok, "levels"},
      {"--input " + dir + "/ok.npy --levels 257" + ok, "levels"},
      {"--input " + dir + "/ok.npy --levels 8 --features contrast,nope" + ok, "nope"},
      {"--input " + dir + "/4d.npy --levels 8" + ok, "4d.npy"},
      {"--input " + dir + "/int.npy --levels 8" + ok, "i4"},
      {"--input " + dir + "/nan.npy --levels 8" + ok, "nan.npy"},
      {"--input " + dir + "/range.npy --levels 8" + ok, "outside [0, 1]"},
      {"--input " + dir + "/trunc.npy --levels 8" + ok, "trunc.npy"},
      {"--input " + dir + "/missing.npy --levels 8" + ok, "missing.npy"},
      {"--input " + dir + "/ok.npy --levels 8 --distances 9" + ok, "no pixel pair"},
      {"--input " + dir + "/ok.npy --levels 8 --distances 0" + ok, "distance"},
      {"--input " + dir + "/ok.npy --levels 8 --offsets 1-0" + ok, "--offsets"},
      {"--input " + dir + "/ok.npy --levels 8 --tile 9x2" + ok, "tile"},
      {"--input " + dir + "/ok.npy --levels 4 --quantized" + ok, "--quantized"},
      {"--input " + dir + "/ok.npy --levels 8 --log-base 3" + ok, "--log-base"},
      {"--levels 8" + ok, "--input"},
      {"--input " + dir + "/ok.npy --levels 8 --convention matlab" + ok, "convention"},
      {"--input " + dir + "/ok.npy --levels 8 --no-such-flag" + ok, "no-such-flag"},
      {"--input " + dir + "/ok.npy --levels 256 --average --backend vulkan --offsets " + eighty +
           ok,
       "loop budget"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.args);
    expect_one_error_line(test::run_vkterrain("features glcm " + c.args), c.needle);
  }
}

}  // namespace
}  // namespace vkt::texture
