// SPDX-License-Identifier: Apache-2.0
// vkterrain.features: the CLI's `features cells | psd | glcm` on NumPy arrays, through the
// same host functions (so they equal their C++ counterparts), on one shared backend per
// (backend, device).
#include <pybind11/stl.h>

#include "host/grid/cell_features.h"
#include "host/sensors/scan_frame.h"
#include "host/spectral/spectrum.h"
#include "host/texture/features.h"
#include "host/texture/glcm.h"
#include "host/texture/glcm_vulkan.h"
#include "python/src/bindings.h"

namespace vkt::py {
namespace {

pb::array_t<float> cells(pb::handle points, float grid_size, float cell, const std::string& backend,
                         std::optional<int> device) {
  PointsArg pts = points_arg(points);
  grid::GridSpec g;
  g.size_m = grid_size;
  g.cell_m = cell;
  try {
    g.validate();
  } catch (const std::invalid_argument& e) {
    std::string what = e.what();
    bad_argument(what.rfind("cell", 0) == 0 ? "cell" : "grid_size", what);
  }
  SharedBackend& b = shared_backend(backend, device);
  Context* ctx = b.choice.context.get();
  grid::CellFeatures f;
  {
    pb::gil_scoped_release release;
    std::lock_guard<std::mutex> hold(b.lock);
    io::PointCloud cloud(pts.points.begin(), pts.points.end());  // the host API takes a vector
    // count_ratio's scale for the sensor told from the scan, as `vkterrain features cells`.
    std::vector<float> scale;
    sensors::count_scale_table(sensors::find_scan_frame(cloud, {}, sensors::SensorSetup{}), g,
                               scale);
    f = ctx ? grid::compute_cell_features_vulkan(*ctx, cloud, g, nullptr, grid::MomentPath::Auto,
                                                 scale)
            : grid::compute_cell_features_cpu(cloud, g, scale);
  }
  return to_array(f.values, {size_t(f.rows), size_t(f.cols), size_t(f.features)});
}

pb::array_t<float> psd(pb::handle profiles, double dx, const std::string& detrend,
                       const std::string& window, const std::string& scaling,
                       std::optional<std::string> bins, const std::string& backend,
                       std::optional<int> device) {
  auto x = checked_array<float>(profiles, "profiles", 2);
  const size_t rows = size_t(x.shape(0)), length = size_t(x.shape(1));
  if (!(dx > 0) || !std::isfinite(dx)) bad_argument("dx", "must be a finite number > 0");
  if (length < 2) bad_argument("profiles", "need at least 2 samples a profile");
  spectral::SpectrumOptions o;
  o.dx = dx;
  std::optional<spectral::BinGrid> grid;
  auto parse = [](const char* arg, auto f) {
    try {
      return f();
    } catch (const std::invalid_argument& e) {
      bad_argument(arg, e.what());
    }
  };
  o.detrend = parse("detrend", [&] { return spectral::parse_detrend(detrend); });
  o.window = parse("window", [&] { return spectral::parse_window(window); });
  o.scaling = parse("scaling", [&] { return spectral::parse_scaling(scaling); });
  if (bins) grid = parse("bins", [&] { return spectral::BinGrid::parse(*bins); });
  SharedBackend& b = shared_backend(backend, device);
  Context* ctx = b.choice.context.get();
  if (ctx && !spectral::vulkan_length_supported(length)) {
    std::string why = "length " + std::to_string(length) +
                      " is not a power of two in [8, 8192], the Vulkan FFT's lengths";
    if (backend == "vulkan") bad_argument("profiles", why + " (use backend=\"cpu\")");
    ctx = nullptr;  // as the CLI: the CPU reference
  }
  size_t columns = grid ? grid->count() : spectral::spectrum_bins(length);
  std::vector<float> out(rows * columns);
  {
    pb::gil_scoped_release release;
    std::lock_guard<std::mutex> hold(b.lock);
    std::span<const float> in(x.data(), rows * length);
    if (ctx) {
      spectral::SpectrumPlan::Config cfg{rows, length, o};
      if (grid) cfg.bins = true, cfg.grid = *grid;
      spectral::SpectrumPlan plan(*ctx, cfg);
      plan.run(in, out);
    } else {
      auto ref = spectral::spectrum_cpu(in, length, o);
      if (grid) ref = spectral::bin_spectrum_cpu(ref, length, o.dx, *grid);
      std::copy(ref.begin(), ref.end(), out.begin());
    }
  }
  return to_array(out, {rows, columns});
}

pb::array_t<float> glcm(pb::handle images, int levels, std::vector<int> distances,
                        std::vector<double> angles, bool symmetric, bool average,
                        const std::string& convention, const std::string& features,
                        const std::string& backend, std::optional<int> device) {
  if (levels < texture::kMinLevels || levels > texture::kMaxLevels)
    bad_argument("levels", "must be in [2, 256], got " + std::to_string(levels));
  if (!pb::isinstance<pb::array>(images))
    bad_argument("images", "expected a NumPy array (H, W) or (N, H, W), uint8 or float32");
  auto a = pb::reinterpret_borrow<pb::array>(images);
  if (a.ndim() == 2) a = a.attr("reshape")(1, a.shape(0), a.shape(1));
  texture::LevelBatch batch;
  const bool u8 = a.dtype().is(pb::dtype::of<uint8_t>());
  if (!u8 && !a.dtype().is(pb::dtype::of<float>()))
    bad_argument("images", "dtype " + pb::str(pb::object(a.dtype())).cast<std::string>() +
                               ", expected uint8 (0..255) or float32 (0..1)");
  try {
    if (u8) {
      auto p = checked_array<uint8_t>(a, "images", 3);
      batch = texture::quantize_u8({p.data(), size_t(p.size())}, size_t(p.shape(0)),
                                   int(p.shape(1)), int(p.shape(2)), levels);
    } else {
      auto p = checked_array<float>(a, "images", 3);
      batch = texture::quantize_float({p.data(), size_t(p.size())}, size_t(p.shape(0)),
                                      int(p.shape(1)), int(p.shape(2)), levels, "images");
    }
  } catch (const std::invalid_argument& e) {
    bad_argument("images", e.what());
  }
  texture::GlcmOptions opt;
  opt.symmetric = symmetric;
  opt.average = average;
  std::vector<int> which;
  texture::Conventions conv;
  try {
    opt.offsets = texture::offsets_from(distances, angles);
  } catch (const std::invalid_argument& e) {
    bad_argument("distances/angles", e.what());
  }
  try {
    which = texture::parse_features(features);
  } catch (const std::invalid_argument& e) {
    bad_argument("features", e.what());
  }
  try {
    conv = texture::conventions_named(convention);
  } catch (const std::exception& e) {
    bad_argument("convention", e.what());
  }
  try {
    texture::validate(batch, opt);
  } catch (const std::invalid_argument& e) {
    bad_argument("images", e.what());
  }
  SharedBackend& b = shared_backend(backend, device);
  std::vector<float> all;
  {
    pb::gil_scoped_release release;
    std::lock_guard<std::mutex> hold(b.lock);
    if (Context* ctx = b.choice.context.get()) {
      texture::GlcmVulkan pipeline(*ctx, batch.count, batch.height, batch.width, batch.levels, opt,
                                   conv);
      all = pipeline.run(batch);
    } else {
      auto f = texture::features_cpu(texture::glcm_cpu(batch, opt), batch.levels, conv);
      all.assign(f.begin(), f.end());
    }
  }
  std::vector<float> out = texture::select_features<float>(all, which);
  std::vector<size_t> shape = {batch.count};
  if (!opt.average) shape.push_back(opt.offsets.size());
  shape.push_back(which.size());
  return to_array(out, shape);
}

}  // namespace

void register_features(pb::module_& root) {
  pb::module_ m = root.def_submodule("features",
                                     "Features of pipelines A, B and C on NumPy arrays "
                                     "(the CLI's `vkterrain features ...`).");
  m.attr("cell_feature_names") = grid::cell_feature_names();
  m.attr("glcm_feature_names") = texture::feature_names();
  m.def("cells", &cells, pb::arg("points"), pb::arg("grid_size") = 100.0f, pb::arg("cell") = 0.5f,
        pb::arg("backend") = "auto", pb::arg("device") = pb::none(),
        "Per-cell features of a scan, as `vkterrain features cells` writes them.\n\n"
        "points: (N, 3) or (N, 4) float32. Returns (rows, cols, len(cell_feature_names))\n"
        "float32 in the order of features.cell_feature_names (count first;\n"
        "host/grid/cell_feature_table.h defines them).\n"
        "Vulkan and the CPU give the same values bit for bit.");
  m.def("psd", &psd, pb::arg("profiles"), pb::arg("dx"), pb::arg("detrend") = "linear",
        pb::arg("window") = "none", pb::arg("scaling") = "density", pb::arg("bins") = pb::none(),
        pb::arg("backend") = "auto", pb::arg("device") = pb::none(),
        "Detrend, window, real FFT and one-sided PSD of each row, as `vkterrain features psd`.\n\n"
        "profiles: (N, L) float32 samples dx metres apart. detrend: linear | mean | none;\n"
        "window: hann | none; scaling: density (m^2/(cycles/m), as scipy.signal.periodogram)\n"
        "or magnitude (|rfft|); bins: \"start:stop:step\" cycles/m averages onto that grid.\n"
        "Returns (N, L/2+1) or (N, bands) float32. Vulkan takes power-of-two L in [8, 8192];\n"
        "other lengths run on the CPU under backend=\"auto\".");
  m.def("glcm", &glcm, pb::arg("images"), pb::arg("levels") = 256,
        pb::arg("distances") = std::vector<int>{1},
        pb::arg("angles") = std::vector<double>{0, 45, 90, 135}, pb::arg("symmetric") = false,
        pb::arg("average") = false, pb::arg("convention") = "paper", pb::arg("features") = "all",
        pb::arg("backend") = "auto", pb::arg("device") = pb::none(),
        "GLCMs and Haralick features, as `vkterrain features glcm` (host/texture/README.md).\n\n"
        "images: (H, W) or (N, H, W), uint8 (v -> floor(v L / 256)) or float32 in [0, 1].\n"
        "convention: paper | skimage; features: \"all\" (the twenty of 001) or comma-separated\n"
        "names of features.glcm_feature_names. Returns (N, offsets, F) float32, or (N, F) with\n"
        "average=True (the mean matrix of all offsets).");
}

}  // namespace vkt::py
