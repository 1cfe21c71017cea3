// SPDX-License-Identifier: Apache-2.0
// vkterrain features glcm: grey-level co-occurrence matrices and Haralick features of a batch
// of images (.npy N x H x W or H x W, uint8 or float in [0, 1]) or of one PNG/PGM, on Vulkan
// or the CPU reference. Output: float32 .npy, N [x TY x TX] [x A] x F (A offsets in the order
// given, distance-major; without A with --average). host/texture/README.md has the details.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <sstream>

#include "host/io/image.h"
#include "host/io/npy.h"
#include "host/texture/features.h"
#include "host/texture/glcm.h"
#include "host/texture/glcm_vulkan.h"
#include "tools/vkterrain/commands.h"

namespace vkt::cli {
namespace {

using texture::Conventions;

struct GlcmArgs {
  CommonOptions common;
  std::string input, out, features = "all", convention = "paper", offsets, tile;
  int levels = 0;
  std::vector<int> distances{1};
  std::vector<double> angles{0, 45, 90, 135};
  bool symmetric = false, average = false, list = false, quantized = false;
  // Overrides of single conventions (empty: the convention's choice).
  std::string homogeneity, energy, correlation, sum_variance, log_base, constant_correlation;
  int first_level = -1;
};

std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

// N x H x W (or H x W) from .npy, else a one-image batch from a PNG/PGM.
// uint8 values are quantised (v -> floor(v L / 256)) unless `quantized` says they already are
// grey levels in [0, L), as skimage's graycomatrix takes them.
texture::LevelBatch from_u8(std::span<const uint8_t> v, size_t n, int h, int w, int levels,
                            bool quantized, const std::string& path) {
  if (!quantized) return texture::quantize_u8(v, n, h, w, levels);
  for (size_t k = 0; k < v.size(); ++k) {
    if (v[k] >= levels) {
      throw std::runtime_error(path + ": --quantized value " + std::to_string(v[k]) + " at pixel " +
                               std::to_string(k) + " is not below --levels " +
                               std::to_string(levels));
    }
  }
  return texture::LevelBatch{n, h, w, levels, std::vector<uint8_t>(v.begin(), v.end())};
}

texture::LevelBatch read_input(const std::string& path, int levels, bool quantized) {
  if (lower_extension(path) != ".npy") {
    io::GrayImage img = io::read_gray_image(path);
    if (img.width <= 0 || img.height <= 0) throw std::runtime_error(path + ": empty image");
    return from_u8(img.pixels, 1, img.height, img.width, levels, quantized, path);
  }
  io::NpyArray a = io::read_npy(path);
  if (a.shape.size() != 2 && a.shape.size() != 3) {
    throw std::runtime_error(path + ": expected shape N x H x W or H x W, got " +
                             std::to_string(a.shape.size()) + " dimensions");
  }
  size_t n = a.shape.size() == 3 ? a.shape[0] : 1;
  size_t h = a.shape[a.shape.size() - 2], w = a.shape.back();
  if (n == 0 || h == 0 || w == 0) throw std::runtime_error(path + ": empty array");
  if (h > (1u << 16) || w > (1u << 16))
    throw std::runtime_error(path + ": image larger than 65536 pixels on a side");
  if (a.dtype == "u1") return from_u8(a.bytes, n, int(h), int(w), levels, quantized, path);
  if (quantized) throw std::runtime_error(path + ": --quantized needs uint8 input, got " + a.dtype);
  if (a.dtype == "f4") {
    std::vector<float> v(a.count());
    std::memcpy(v.data(), a.bytes.data(), v.size() * sizeof(float));
    return texture::quantize_float(v, n, int(h), int(w), levels, path);
  }
  if (a.dtype == "f8") {
    std::vector<double> v(a.count());
    std::memcpy(v.data(), a.bytes.data(), v.size() * sizeof(double));
    return texture::quantize_double(v, n, int(h), int(w), levels, path);
  }
  throw std::runtime_error(path + ": dtype " + a.dtype +
                           " is not supported (uint8, or float32/float64 in [0, 1])");
}

// "dx:dy,dx:dy,..."
std::vector<texture::Offset> parse_offsets(const std::string& text) {
  std::vector<texture::Offset> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    texture::Offset o;
    char colon = 0, extra = 0;
    std::stringstream is(item);
    if (!(is >> o.dx >> colon >> o.dy) || colon != ':' || (is >> extra)) {
      throw std::runtime_error("--offsets: '" + item + "' is not dx:dy (e.g. 1:0,0:1)");
    }
    out.push_back(o);
  }
  if (out.empty()) throw std::runtime_error("--offsets: no offset given");
  return out;
}

std::pair<int, int> parse_tile(const std::string& text) {
  int h = 0, w = 0;
  char x = 0, extra = 0;
  std::stringstream is(text);
  if (!(is >> h)) throw std::runtime_error("--tile: '" + text + "' is not H or HxW");
  w = h;
  if (is >> x) {
    if ((x != 'x' && x != 'X') || !(is >> w) || (is >> extra)) {
      throw std::runtime_error("--tile: '" + text + "' is not H or HxW");
    }
  }
  if (h <= 0 || w <= 0) throw std::runtime_error("--tile: sizes must be positive");
  return {h, w};
}

Conventions conventions_from(const GlcmArgs& a) {
  Conventions c = texture::conventions_named(a.convention);
  auto bad = [](const std::string& flag, const std::string& v) {
    return std::runtime_error(flag + ": unknown value '" + v + "'");
  };
  if (!a.homogeneity.empty()) {
    if (a.homogeneity == "absolute")
      c.homogeneity = Conventions::Homogeneity::Absolute;
    else if (a.homogeneity == "squared")
      c.homogeneity = Conventions::Homogeneity::Squared;
    else
      throw bad("--homogeneity", a.homogeneity);
  }
  if (!a.energy.empty()) {
    if (a.energy == "asm")
      c.energy = Conventions::Energy::Asm;
    else if (a.energy == "root")
      c.energy = Conventions::Energy::Root;
    else
      throw bad("--energy", a.energy);
  }
  if (!a.correlation.empty()) {
    if (a.correlation == "std")
      c.correlation = Conventions::Correlation::StdDev;
    else if (a.correlation == "variance")
      c.correlation = Conventions::Correlation::Variance;
    else
      throw bad("--correlation", a.correlation);
  }
  if (!a.sum_variance.empty()) {
    if (a.sum_variance == "sum-average")
      c.sum_variance = Conventions::SumVariance::AboutSumAverage;
    else if (a.sum_variance == "sum-entropy")
      c.sum_variance = Conventions::SumVariance::AboutSumEntropy;
    else
      throw bad("--sum-variance", a.sum_variance);
  }
  if (!a.log_base.empty()) {
    if (a.log_base == "e")
      c.log_base = std::exp(1.0);
    else if (a.log_base == "2")
      c.log_base = 2;
    else if (a.log_base == "10")
      c.log_base = 10;
    else
      throw bad("--log-base", a.log_base);
  }
  if (!a.constant_correlation.empty()) {
    if (a.constant_correlation == "nan")
      c.constant_correlation = std::nan("");
    else if (a.constant_correlation == "0")
      c.constant_correlation = 0;
    else if (a.constant_correlation == "1")
      c.constant_correlation = 1;
    else
      throw bad("--constant-correlation", a.constant_correlation);
  }
  if (a.first_level >= 0) c.first_level = a.first_level;
  return c;
}

void run_glcm(const GlcmArgs& a) {
  std::vector<int> which = texture::parse_features(a.features);
  nlohmann::json names = nlohmann::json::array();
  for (int f : which) names.push_back(texture::feature_names()[f]);
  if (a.list) {
    Session session(a.common, false);
    if (!a.common.json) {
      for (int f : which) std::printf("%s\n", texture::feature_names()[f].c_str());
    }
    session.finish({{"features", names}});
    return;
  }
  if (a.input.empty()) throw std::runtime_error("features glcm: --input is required");
  if (a.out.empty()) throw std::runtime_error("features glcm: --out is required");
  if (a.levels < texture::kMinLevels || a.levels > texture::kMaxLevels) {
    throw std::runtime_error("--levels: must be in [2, 256], got " + std::to_string(a.levels));
  }
  Conventions conv = conventions_from(a);
  texture::GlcmOptions opt;
  opt.symmetric = a.symmetric;
  opt.average = a.average;
  try {
    opt.offsets =
        a.offsets.empty() ? texture::offsets_from(a.distances, a.angles) : parse_offsets(a.offsets);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(std::string("offsets: ") + e.what());
  }

  Session session(a.common);
  texture::LevelBatch batch;
  {
    Profiler::CpuScope s(session.profiler(), "read_input");
    batch = read_input(a.input, a.levels, a.quantized);
  }
  size_t images = batch.count;
  int tiles_y = 0, tiles_x = 0;
  if (!a.tile.empty()) {
    auto [th, tw] = parse_tile(a.tile);
    tiles_y = batch.height / th;
    tiles_x = batch.width / tw;
    try {
      batch = texture::tiles_of(batch, th, tw);
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(a.input + ": " + e.what());
    }
  }
  try {
    texture::validate(batch, opt);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(a.input + ": " + e.what());
  }

  std::vector<float> all;
  if (Context* ctx = session.context()) {
    texture::GlcmVulkan pipeline(*ctx, batch.count, batch.height, batch.width, batch.levels, opt,
                                 conv);
    all = pipeline.run(batch, session.profiler());
  } else {
    Profiler::CpuScope s(session.profiler(), "glcm_cpu");
    auto f = texture::features_cpu(texture::glcm_cpu(batch, opt), batch.levels, conv);
    all.assign(f.begin(), f.end());
  }
  std::vector<float> out = texture::select_features<float>(all, which);

  std::vector<size_t> shape = {images};
  if (!a.tile.empty()) shape.insert(shape.end(), {size_t(tiles_y), size_t(tiles_x)});
  if (!opt.average) shape.push_back(opt.offsets.size());
  shape.push_back(which.size());
  {
    Profiler::CpuScope s(session.profiler(), "write_output");
    io::write_npy<float>(a.out, out, shape);
  }
  nlohmann::json offsets = nlohmann::json::array();
  for (auto o : opt.offsets) offsets.push_back({o.dx, o.dy});
  if (!a.common.json) {
    std::string dims;
    for (size_t k = 0; k < shape.size(); ++k) dims += (k ? " x " : "") + std::to_string(shape[k]);
    std::printf("glcm: %zu matrices of %d levels (%zu offsets%s) on %s -> %s (%s float32)\n",
                texture::matrix_count(batch, opt), batch.levels, opt.offsets.size(),
                opt.average ? ", averaged" : "", session.device().c_str(), a.out.c_str(),
                dims.c_str());
  }
  session.finish({{"input", a.input},
                  {"out", a.out},
                  {"images", images},
                  {"height", batch.height},
                  {"width", batch.width},
                  {"levels", batch.levels},
                  {"offsets", offsets},
                  {"symmetric", opt.symmetric},
                  {"average", opt.average},
                  {"convention", a.convention},
                  {"features", names},
                  {"shape", shape}});
}

}  // namespace

void register_texture_commands(CommandGroups& groups) {
  static GlcmArgs a;
  CLI::App* cmd = groups.features->add_subcommand(
      "glcm", "grey-level co-occurrence matrices and Haralick texture features (seeds 001, 002)");
  add_common_options(cmd, a.common);
  cmd->add_option("--input", a.input,
                  "images: .npy (N x H x W or H x W, uint8 or float in [0, 1]) or PNG/PGM");
  cmd->add_option("--out", a.out, "output .npy, float32: N [x TY x TX] [x A] x F");
  cmd->add_option("--levels", a.levels, "grey levels L, 2..256 (uint8 v -> floor(v L / 256))");
  cmd->add_option("--distances", a.distances, "pixel distances (with --angles)")
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_option("--angles", a.angles,
                  "angles in degrees, skimage's convention: 0 right, 90 the row below")
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_option("--offsets", a.offsets,
                  "explicit offsets dx:dy,... instead of distances x angles");
  cmd->add_option("--tile", a.tile, "features of the non-overlapping H or HxW tiles of each image");
  cmd->add_flag("--quantized", a.quantized,
                "uint8 input already holds grey levels in [0, L) (skimage's input)");
  cmd->add_flag("--symmetric", a.symmetric, "count each pair in both orders (P + P^T)");
  cmd->add_flag("--average", a.average,
                "one matrix per image: the mean of the offsets' normalised matrices");
  cmd->add_option("--features", a.features,
                  "all (the twenty of seed 001) or a comma-separated list")
      ->capture_default_str();
  cmd->add_option("--convention", a.convention, "paper (seeds 001/002) or skimage (graycoprops)")
      ->check(CLI::IsMember({"paper", "skimage"}))
      ->capture_default_str();
  cmd->add_option("--homogeneity", a.homogeneity,
                  "override: absolute (1/(1+|i-j|)) or squared (1/(1+(i-j)^2))");
  cmd->add_option("--energy", a.energy, "override: asm (sum p^2) or root (sqrt of it)");
  cmd->add_option("--correlation", a.correlation,
                  "override: std (cov / sx sy) or variance (002's Eq. 3 literally)");
  cmd->add_option("--sum-variance", a.sum_variance,
                  "override: sum-average or sum-entropy (Haralick's typo)");
  cmd->add_option("--log-base", a.log_base, "override: e, 2 or 10");
  cmd->add_option("--constant-correlation", a.constant_correlation,
                  "override: correlation of a constant image, 1, 0 or nan");
  cmd->add_option("--first-level", a.first_level, "override: grey levels counted from 0 or 1")
      ->check(CLI::Range(0, 1));
  cmd->add_flag("--list", a.list, "print the feature names in output order and exit");
  cmd->callback([] { run_glcm(a); });
}

}  // namespace vkt::cli
