// SPDX-License-Identifier: Apache-2.0
#include "host/spectral/iri.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <unsupported/Eigen/MatrixFunctions>

#include "host/io/npy.h"

namespace vkt::spectral {

namespace {

constexpr double kMaxGoldenCarDx = 0.25;  // ASTM E1926's largest sample interval
// Irregular profiles are resampled finer than that: on profile_2.txt (steps 0.025-0.494 m) a
// 0.25 m grid loses 2 % of the IRI to interpolation between wide gaps, a 0.1 m grid 1 %.
constexpr double kResampledDx = 0.1;

std::string row_text(size_t i) { return "row " + std::to_string(i + 1); }

bool parse_pair(const std::string& line, double& a, double& b) {
  std::string t = line;
  std::replace_if(
      t.begin(), t.end(), [](char c) { return c == ',' || c == ';' || c == '\t'; }, ' ');
  std::istringstream in(t);
  std::string sa, sb, extra;
  if (!(in >> sa >> sb) || (in >> extra)) return false;
  size_t ea = 0, eb = 0;
  try {
    a = std::stod(sa, &ea);
    b = std::stod(sb, &eb);
  } catch (const std::exception&) {
    return false;
  }
  return ea == sa.size() && eb == sb.size();
}

void read_text_profile(const std::string& path, std::vector<double>& x, std::vector<double>& y) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  std::string line;
  size_t number = 0, data_rows = 0;
  while (std::getline(in, line)) {
    ++number;
    if (auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    double a, b;
    if (!parse_pair(line, a, b)) {
      if (data_rows == 0 && number == 1) continue;  // a header
      throw std::runtime_error(path + ": line " + std::to_string(number) +
                               " is not two numbers (x elevation)");
    }
    x.push_back(a);
    y.push_back(b);
    ++data_rows;
  }
}

void read_npy_profile(const std::string& path, std::vector<double>& x, std::vector<double>& y) {
  io::NpyArray a = io::read_npy(path);
  if (a.shape.size() != 2 || a.shape[1] != 2)
    throw std::runtime_error(path + ": expected an N x 2 array (x, elevation)");
  const size_t n = a.shape[0];
  for (size_t i = 0; i < n; ++i)
    for (size_t c = 0; c < 2; ++c) {
      double v;
      if (a.dtype == "f8") {
        std::memcpy(&v, a.bytes.data() + (2 * i + c) * 8, 8);
      } else if (a.dtype == "f4") {
        float f;
        std::memcpy(&f, a.bytes.data() + (2 * i + c) * 4, 4);
        v = f;
      } else {
        throw std::runtime_error(path + ": dtype " + a.dtype + ", expected f4 or f8");
      }
      (c == 0 ? x : y).push_back(v);
    }
}

// The slope-driven recursion over one profile; acc[0] the whole profile's sum of |zs - zu|,
// acc[1 + j] segment j's.
template <class T>
void iri_sums(const T* y, const IriLayout& l, const IriFilter& f, double dx,
              std::vector<double>& acc) {
  acc.assign(l.outputs(), 0.0);
  const double s0 = (double(y[l.lead_in]) - double(y[0])) / (l.lead_in * dx);
  double z[4] = {s0, 0, s0, 0};
  const double inv_base = 1.0 / (l.base * dx);
  const uint32_t steps = l.length - l.base;
  for (uint32_t i = 0; i < steps; ++i) {
    const double s = (double(y[i + l.base]) - double(y[i])) * inv_base;
    double n[4];
    for (int r = 0; r < 4; ++r)
      n[r] = f.st[4 * r] * z[0] + f.st[4 * r + 1] * z[1] + f.st[4 * r + 2] * z[2] +
             f.st[4 * r + 3] * z[3] + f.pr[r] * s;
    std::copy_n(n, 4, z);
    const double rect = std::fabs(z[0] - z[2]);
    acc[0] += rect;
    const uint32_t seg = i / l.segment_steps;
    if (seg < l.segments) acc[1 + seg] += rect;
  }
}

// Cubic Hermite interpolation onto x0 + j dx with second-order three-point slopes at the
// samples (numpy.gradient's rule for uneven steps): road_profile.h's Catmull-Rom chord slopes
// are first-order on uneven steps and lose 4 % of profile_2.txt's IRI, these 1 %.
std::vector<double> hermite_resample(std::span<const double> x, std::span<const double> y,
                                     double x0, double dx, size_t count) {
  const size_t n = x.size();
  std::vector<double> m(n);
  m[0] = (y[1] - y[0]) / (x[1] - x[0]);
  m[n - 1] = (y[n - 1] - y[n - 2]) / (x[n - 1] - x[n - 2]);
  for (size_t i = 1; i + 1 < n; ++i) {
    const double a = x[i] - x[i - 1], b = x[i + 1] - x[i];
    m[i] = (a * a * (y[i + 1] - y[i]) + b * b * (y[i] - y[i - 1])) / (a * b * (a + b));
  }
  std::vector<double> out(count);
  size_t i = 0;
  for (size_t j = 0; j < count; ++j) {
    const double target = std::min(x0 + double(j) * dx, x[n - 1]);
    while (i + 2 < n && x[i + 1] <= target) ++i;
    const double h = x[i + 1] - x[i], t = (target - x[i]) / h, t2 = t * t, t3 = t2 * t;
    out[j] = (2 * t3 - 3 * t2 + 1) * y[i] + (t3 - 2 * t2 + t) * h * m[i] +
             (-2 * t3 + 3 * t2) * y[i + 1] + (t3 - t2) * h * m[i + 1];
  }
  return out;
}

}  // namespace

UniformProfile make_uniform_profile(std::span<const double> x, std::span<const double> y) {
  if (x.size() != y.size()) throw std::invalid_argument("profile: x and elevation differ in count");
  if (x.size() < 3) throw std::invalid_argument("profile: fewer than 3 samples");
  for (size_t i = 0; i < x.size(); ++i)
    if (!std::isfinite(x[i]) || !std::isfinite(y[i]))
      throw std::invalid_argument("profile: " + row_text(i) + " is not finite (NaN or inf)");
  for (size_t i = 1; i < x.size(); ++i)
    if (!(x[i] > x[i - 1]))
      throw std::invalid_argument("profile: x is not strictly increasing at " + row_text(i));
  UniformProfile p;
  p.x0 = x.front();
  const double mean_dx = (x.back() - x.front()) / double(x.size() - 1);
  double worst = 0;
  for (size_t i = 1; i < x.size(); ++i)
    worst = std::max(worst, std::fabs(x[i] - x[i - 1] - mean_dx));
  if (worst <= 0.01 * mean_dx && mean_dx <= kMaxGoldenCarDx) {
    p.dx = mean_dx;
    p.y.assign(y.begin(), y.end());
    p.method = "uniform input";
    return p;
  }
  p.dx = std::min(mean_dx, kResampledDx);
  const size_t count = size_t(std::floor((x.back() - x.front()) / p.dx + 1e-9)) + 1;
  p.y = hermite_resample(x, y, p.x0, p.dx, count);
  p.resampled = true;
  std::ostringstream m;
  m << "resampled onto a uniform " << p.dx
    << " m grid (the mean step, at most 0.1 m) by cubic Hermite interpolation with "
       "three-point (second-order, numpy.gradient's) slopes";
  p.method = m.str();
  return p;
}

void read_profile(const std::string& path, std::vector<double>& x, std::vector<double>& y) {
  x.clear();
  y.clear();
  auto ends_with = [&](const char* e) {
    std::string s(e);
    return path.size() >= s.size() && path.compare(path.size() - s.size(), s.size(), s) == 0;
  };
  if (ends_with(".npy")) {
    read_npy_profile(path, x, y);
  } else if (ends_with(".txt") || ends_with(".csv")) {
    read_text_profile(path, x, y);
  } else {
    throw std::runtime_error(path + ": expected .txt, .csv or .npy");
  }
  if (x.empty()) throw std::runtime_error(path + ": no profile samples");
}

IriFilter iri_filter(const QuarterCar& car, double speed_kmh, double dx) {
  if (!(speed_kmh > 0) || !(dx > 0)) throw std::invalid_argument("IRI: speed and dx must be > 0");
  const QuarterCarStateSpace ss = quarter_car_state_space(car);
  const double dt = dx / (speed_kmh / 3.6);
  // The input held over the step rides along as a fifth state with zero derivative.
  Eigen::Matrix<double, 5, 5> m = Eigen::Matrix<double, 5, 5>::Zero();
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) m(r, c) = ss.a[4 * r + c] * dt;
    m(r, 4) = ss.b[r] * dt;
  }
  const Eigen::Matrix<double, 5, 5> e = m.exp();
  IriFilter f;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) f.st[4 * r + c] = e(r, c);
    f.pr[r] = e(r, 4);
  }
  return f;
}

IriLayout iri_layout(size_t length, double dx, const IriOptions& o) {
  if (!(dx > 0) || !std::isfinite(dx)) throw std::invalid_argument("IRI: dx must be > 0");
  if (!(o.segment_m > 0) || !(o.base_m > 0) || !(o.lead_in_m > 0))
    throw std::invalid_argument("IRI: segment, base and lead-in must be > 0");
  const double covered = double(length > 0 ? length - 1 : 0) * dx;
  if (covered + 1e-9 < o.lead_in_m + o.segment_m) {
    std::ostringstream m;
    m << "profile covers " << covered << " m, shorter than the " << o.lead_in_m
      << " m lead-in plus one " << o.segment_m << " m segment";
    throw std::invalid_argument(m.str());
  }
  IriLayout l;
  l.length = uint32_t(length);
  l.base = uint32_t(std::max<long>(1, std::lround(o.base_m / dx)));
  l.lead_in = uint32_t(std::max<long>(1, std::lround(o.lead_in_m / dx)));
  l.segment_steps = uint32_t(std::max<long>(1, std::lround(o.segment_m / dx)));
  l.segments = (l.length - l.base) / l.segment_steps;
  return l;
}

IriResult iri_cpu(const UniformProfile& p, const IriOptions& o) {
  const IriLayout l = iri_layout(p.y.size(), p.dx, o);
  const IriFilter f = iri_filter(o.car, o.speed_kmh, p.dx);
  std::vector<double> acc;
  iri_sums(p.y.data(), l, f, p.dx, acc);
  IriResult r;
  r.base_samples = l.base;
  r.lead_in_samples = l.lead_in;
  r.iri_m_per_km = 1000.0 * acc[0] / double(l.length - l.base);
  for (uint32_t j = 0; j < l.segments; ++j) {
    const double start = p.x0 + double(j) * l.segment_steps * p.dx;
    r.segments.push_back(
        {start, start + l.segment_steps * p.dx, 1000.0 * acc[1 + j] / double(l.segment_steps)});
  }
  return r;
}

std::vector<float> iri_batch_cpu(std::span<const float> profiles, size_t length, double dx,
                                 const IriOptions& o) {
  const IriLayout l = iri_layout(length, dx, o);
  if (profiles.size() % length) throw std::invalid_argument("IRI: profiles are not N x length");
  const IriFilter f = iri_filter(o.car, o.speed_kmh, dx);
  const size_t n = profiles.size() / length;
  std::vector<float> out(n * l.outputs());
  std::vector<double> acc;
  for (size_t r = 0; r < n; ++r) {
    iri_sums(&profiles[r * length], l, f, dx, acc);
    out[r * l.outputs()] = float(1000.0 * acc[0] / double(l.length - l.base));
    for (uint32_t j = 0; j < l.segments; ++j)
      out[r * l.outputs() + 1 + j] = float(1000.0 * acc[1 + j] / double(l.segment_steps));
  }
  return out;
}

std::vector<float> iri_batch_vulkan(Context& ctx, std::span<const float> profiles, size_t length,
                                    double dx, const IriOptions& o, Profiler* profiler) {
  const IriLayout l = iri_layout(length, dx, o);
  if (profiles.size() % length) throw std::invalid_argument("IRI: profiles are not N x length");
  const uint32_t n = uint32_t(profiles.size() / length);
  if (n == 0) return {};
  const IriFilter f = iri_filter(o.car, o.speed_kmh, dx);
  IriPush push{};
  for (int i = 0; i < 16; ++i) push.st[i] = float(f.st[i]);
  for (int i = 0; i < 4; ++i) push.pr[i] = float(f.pr[i]);
  push.inv_base_m = float(1.0 / (l.base * dx));
  push.inv_lead_in_m = float(1.0 / (l.lead_in * dx));
  push.rows = n;
  push.samples = l.length;
  push.base = l.base;
  push.lead_in = l.lead_in;
  push.segment_steps = l.segment_steps;
  push.segments = l.segments;
  Buffer<float> in(ctx, profiles), out(ctx, size_t(n) * l.outputs());
  Kernel kernel(ctx, "iri", {64, 1, 1});
  CommandList list(ctx);
  list.begin();
  list.begin_region("iri");
  list.dispatch(kernel, {&in, &out}, push, {n});
  list.end_region();
  list.end();
  list.run(profiler);
  return out.download();
}

}  // namespace vkt::spectral
