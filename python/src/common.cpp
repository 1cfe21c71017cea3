// SPDX-License-Identifier: Apache-2.0
#include <pybind11/stl.h>

#include <cerrno>
#include <cmath>
#include <filesystem>
#include <map>

#include "python/src/bindings.h"

namespace vkt::py {

void bad_argument(const std::string& arg, const std::string& what) {
  throw pb::value_error(arg + ": " + what);
}

void require_file(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::exists(path, ec)) return;
  // FileNotFoundError(errno, strerror, filename), as open() raises it.
  pb::object e = pb::module_::import("builtins")
                     .attr("FileNotFoundError")(ENOENT, "No such file or directory", path);
  PyErr_SetObject(reinterpret_cast<PyObject*>(Py_TYPE(e.ptr())), e.ptr());
  throw pb::error_already_set();
}

namespace {

std::string shape_text(const pb::array& a) {
  std::string s = "(";
  for (pb::ssize_t k = 0; k < a.ndim(); ++k) s += (k ? ", " : "") + std::to_string(a.shape(k));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

template <class T>
const char* dtype_name() {
  if constexpr (std::is_same_v<T, float>) return "float32";
  if constexpr (std::is_same_v<T, double>) return "float64";
  if constexpr (std::is_same_v<T, int32_t>) return "int32";
  if constexpr (std::is_same_v<T, uint8_t>) return "uint8";
  return "?";
}

}  // namespace

template <class T>
pb::array_t<T, pb::array::c_style> checked_array(pb::handle obj, const char* arg, int ndim,
                                                 bool finite) {
  if (!pb::isinstance<pb::array>(obj))
    bad_argument(arg, std::string("expected a NumPy array, got ") +
                          pb::str(obj.get_type().attr("__name__")).cast<std::string>());
  auto a = pb::reinterpret_borrow<pb::array>(obj);
  if (!a.dtype().is(pb::dtype::of<T>()))
    bad_argument(arg, "dtype " + pb::str(pb::object(a.dtype())).cast<std::string>() +
                          ", expected " + dtype_name<T>() + " (convert with .astype(numpy." +
                          dtype_name<T>() + "))");
  if (a.ndim() != ndim)
    bad_argument(arg,
                 "shape " + shape_text(a) + ", expected " + std::to_string(ndim) + " dimensions");
  if (a.size() == 0) bad_argument(arg, "empty array, shape " + shape_text(a));
  // array_t::ensure returns the array itself when it already is C-contiguous, else one copy.
  auto c = pb::array_t<T, pb::array::c_style>::ensure(a);
  if (!c) throw pb::error_already_set();
  if constexpr (std::is_floating_point_v<T>) {
    if (finite) {
      const T* p = c.data();
      for (pb::ssize_t i = 0; i < c.size(); ++i) {
        if (!std::isfinite(p[i])) {
          bad_argument(arg, "element " + std::to_string(i) + " (flat index) is " +
                                (std::isnan(p[i]) ? "NaN" : "infinite"));
        }
      }
    }
  }
  return c;
}

template pb::array_t<float, pb::array::c_style> checked_array<float>(pb::handle, const char*, int,
                                                                     bool);
template pb::array_t<double, pb::array::c_style> checked_array<double>(pb::handle, const char*, int,
                                                                       bool);
template pb::array_t<int32_t, pb::array::c_style> checked_array<int32_t>(pb::handle, const char*,
                                                                         int, bool);
template pb::array_t<uint8_t, pb::array::c_style> checked_array<uint8_t>(pb::handle, const char*,
                                                                         int, bool);

PointsArg points_arg(pb::handle obj, const char* arg) {
  auto a = checked_array<float>(obj, arg, 2, false);
  const pb::ssize_t n = a.shape(0), k = a.shape(1);
  if (k != 3 && k != 4)
    bad_argument(arg, "shape (" + std::to_string(n) + ", " + std::to_string(k) +
                          "), expected (N, 3) or (N, 4): x, y, z[, intensity]");
  const float* p = a.data();
  for (pb::ssize_t i = 0; i < n * k; ++i) {
    if (!std::isfinite(p[i]))
      bad_argument(arg, "point " + std::to_string(i / k) + " has a non-finite " + "xyzi"[i % k] +
                            " (" + (std::isnan(p[i]) ? "NaN" : "Inf") + ")");
  }
  PointsArg out;
  out.keep = a;
  if (k == 4) {
    out.points = {reinterpret_cast<const io::Point*>(p), size_t(n)};
  } else {
    out.copy.resize(size_t(n));
    for (pb::ssize_t i = 0; i < n; ++i) out.copy[i] = {p[3 * i], p[3 * i + 1], p[3 * i + 2], 0.f};
    out.points = out.copy;
  }
  return out;
}

namespace {
thread_local std::string g_warning;  // choose_backend's fallback line, raised as a Python warning
void remember_warning(const std::string& w) { g_warning = w; }
}  // namespace

BackendChoice choose(const std::string& backend, std::optional<int> device,
                     bool (*supported)(const DeviceInfo&), const char* need) {
  Backend b;
  try {
    b = parse_backend(backend);
  } catch (const std::invalid_argument&) {
    bad_argument("backend", "'" + backend + "' is not one of: auto, vulkan, cpu");
  }
  ContextOptions co;
  co.device = device.value_or(-1);
  g_warning.clear();
  BackendChoice c;
  {
    pb::gil_scoped_release release;  // instance and device creation take a while
    c = choose_backend(b, co, remember_warning);
  }
  if (c.context && supported && !supported(c.context->info())) {
    std::string msg = c.device + " lacks " + need;
    if (b == Backend::Vulkan) throw VulkanError(msg + " (use backend=\"cpu\")");
    g_warning = msg + "; falling back to the CPU backend";
    c.context.reset();
    c.backend = c.device = "cpu";
  }
  if (!g_warning.empty()) PyErr_WarnEx(PyExc_RuntimeWarning, g_warning.c_str(), 1);
  return c;
}

SharedBackend& shared_backend(const std::string& backend, std::optional<int> device) {
  static std::map<std::pair<std::string, int>, std::unique_ptr<SharedBackend>> cache;
  auto key = std::make_pair(backend, device.value_or(-1));
  auto it = cache.find(key);  // the GIL serialises the cache itself
  if (it != cache.end()) return *it->second;
  auto s = std::make_unique<SharedBackend>();
  s->choice = choose(backend, device);
  return *cache.emplace(key, std::move(s)).first->second;
}

pb::array_t<float> to_array(const std::vector<float>& values, std::vector<size_t> shape) {
  std::vector<pb::ssize_t> s(shape.begin(), shape.end());
  pb::array_t<float> a(s);
  std::copy(values.begin(), values.end(), a.mutable_data());
  return a;
}

}  // namespace vkt::py
