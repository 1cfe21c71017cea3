// SPDX-License-Identifier: Apache-2.0
// What the binding files share: argument checks that raise the Python exceptions users expect
// (a ValueError naming the argument, FileNotFoundError for a missing file), the backend choice
// with its fallback warning, and one registration function per file (module.cpp calls them).
#pragma once
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "host/io/point_cloud.h"
#include "runtime/vkt.h"

namespace vkt::py {

namespace pb = pybind11;

// ValueError("<arg>: <what>").
[[noreturn]] void bad_argument(const std::string& arg, const std::string& what);
// FileNotFoundError(ENOENT, "No such file or directory", path) unless `path` exists.
void require_file(const std::string& path);

// A NumPy array of dtype T, `ndim` dimensions, C-contiguous: the caller's memory itself when it
// already is one (zero-copy), one copy otherwise (strided views). Another dtype, another number
// of dimensions, an empty array or (finite) a NaN/Inf raises ValueError naming `arg`.
template <class T>
pb::array_t<T, pb::array::c_style> checked_array(pb::handle obj, const char* arg, int ndim,
                                                 bool finite = true);

// Points (N, 3) or (N, 4) float32 as the classifier takes them: the (N, 4) C-contiguous array
// itself (zero-copy), else one copy with intensity 0 for (N, 3). `keep` holds the array.
struct PointsArg {
  std::span<const io::Point> points;
  std::vector<io::Point> copy;
  pb::object keep;
};
PointsArg points_arg(pb::handle obj, const char* arg = "points");

// A backend as the CLI's --backend/--device choose it, plus the device-feature check the CLI's
// Session::require_device makes: "auto" falls back to the CPU with a RuntimeWarning, "vulkan"
// raises RuntimeError carrying the Vulkan error. Call with the GIL held.
BackendChoice choose(const std::string& backend, std::optional<int> device,
                     bool (*supported)(const DeviceInfo&) = nullptr, const char* need = nullptr);

// One shared backend per (backend, device) for the one-shot functions (features.*, classify.*):
// a Vulkan context costs a few hundred milliseconds to create. `lock` serialises its use (a
// Context is used from one thread at a time); the GIL is released while it is held.
struct SharedBackend {
  BackendChoice choice;
  std::mutex lock;
};
SharedBackend& shared_backend(const std::string& backend, std::optional<int> device);

// A float32 array of `shape` that owns a copy of `values`.
pb::array_t<float> to_array(const std::vector<float>& values, std::vector<size_t> shape);

void register_core(pb::module_& m);        // devices, read_points, write_outputs
void register_classifier(pb::module_& m);  // TerrainClassifier, ScanResult
void register_features(pb::module_& m);    // features.cells / psd / glcm
void register_classify(pb::module_& m);    // classify.Pnn / Svm, update_rule

}  // namespace vkt::py
