// SPDX-License-Identifier: Apache-2.0
// Drive directory format (host/fusion/README.md): manifest.json plus one .npy per stream.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "host/fusion/drive_log.h"
#include "host/io/image.h"
#include "host/io/npy.h"

namespace vkt::fusion {
namespace {

namespace fs = std::filesystem;

nlohmann::json lrf_json(const LrfGeometry& g, const std::string& name, double rate) {
  return {{"file", name + ".npy"},  {"t_file", name + "_t.npy"},  {"rate_hz", rate},
          {"beams", g.beams},       {"first_deg", g.first_deg},   {"step_deg", g.step_deg},
          {"height_m", g.height_m}, {"tilt_deg", g.tilt_deg},     {"footprint_m", g.footprint_m},
          {"roi_m", g.roi_m},       {"units", "m, 0 = no return"}};
}

[[noreturn]] void fail(const std::string& file, const std::string& what) {
  throw std::runtime_error(file + ": " + what);
}

std::string shape_text(const std::vector<size_t>& shape) {
  std::ostringstream o;
  o << "(";
  for (size_t i = 0; i < shape.size(); ++i) o << (i ? ", " : "") << shape[i];
  o << ")";
  return o.str();
}

template <class T>
std::vector<T> read_array(const std::string& dir, const std::string& name,
                          std::vector<size_t> expect) {
  std::string path = (fs::path(dir) / name).string();
  if (!fs::exists(path)) fail(path, "missing (the manifest lists it)");
  std::vector<size_t> shape;
  std::vector<T> data = io::read_npy_as<T>(path, &shape);
  bool ok = shape.size() == expect.size();
  for (size_t i = 0; ok && i < shape.size(); ++i) ok = expect[i] == 0 || expect[i] == shape[i];
  if (!ok) {
    std::string want = "(";
    for (size_t i = 0; i < expect.size(); ++i)
      want += (i ? ", " : "") + (expect[i] ? std::to_string(expect[i]) : std::string("N"));
    fail(path, "shape " + shape_text(shape) + ", expected " + want + ")");
  }
  if constexpr (std::is_floating_point_v<T>) {
    for (size_t i = 0; i < data.size(); ++i)
      if (!std::isfinite(double(data[i])))
        fail(path, "value " + std::to_string(i) + " is not finite");
  }
  return data;
}

void check_times(const std::string& dir, const std::string& name, const std::vector<double>& t,
                 size_t rows) {
  std::string path = (fs::path(dir) / name).string();
  if (t.size() != rows)
    fail(path, std::to_string(t.size()) + " time stamps for " + std::to_string(rows) + " samples");
  if (t.empty()) fail(path, "no samples");
  for (size_t i = 1; i < t.size(); ++i)
    if (!(t[i] > t[i - 1])) fail(path, "time stamps not increasing at " + std::to_string(i));
}

double number(const nlohmann::json& j, const char* key, const std::string& file) {
  if (!j.contains(key) || !j[key].is_number())
    fail(file, std::string("missing number '") + key + "'");
  return j[key].get<double>();
}

LrfGeometry lrf_from_json(const nlohmann::json& j, const std::string& file) {
  LrfGeometry g;
  g.beams = int(number(j, "beams", file));
  g.first_deg = number(j, "first_deg", file);
  g.step_deg = number(j, "step_deg", file);
  g.height_m = number(j, "height_m", file);
  g.tilt_deg = number(j, "tilt_deg", file);
  g.footprint_m = number(j, "footprint_m", file);
  g.roi_m = number(j, "roi_m", file);
  if (g.beams < 8 || g.beams > 4096 || !(g.step_deg > 0) || !(g.height_m > 0) || !(g.roi_m > 0))
    fail(file, "implausible laser scanner geometry");
  return g;
}

}  // namespace

const char* terrain_name(int terrain) {
  static const char* names[] = {"asphalt", "concrete", "grass", "gravel"};
  return terrain >= 0 && terrain < kTerrainCount ? names[terrain] : "unknown";
}

int32_t terrain_at(const std::vector<Stretch>& stretches, double s) {
  auto it = std::upper_bound(stretches.begin(), stretches.end(), s,
                             [](double v, const Stretch& st) { return v < st.end_m; });
  if (it == stretches.end() || s < it->start_m) return -1;
  return it->terrain;
}

nlohmann::json DriveLog::manifest() const {
  nlohmann::json st = nlohmann::json::array();
  for (const Stretch& s : stretches)
    st.push_back({{"start_m", s.start_m},
                  {"end_m", s.end_m},
                  {"terrain", terrain_name(s.terrain)},
                  {"terrain_id", s.terrain},
                  {"gd_n0_m3", s.gd_n0},
                  {"texture_rms_m", s.texture_rms},
                  {"target_kmh", s.target_kmh},
                  {"stop_at_m", s.stop_at_m}});
  return {
      {"format", "vkterrain-drive"},
      {"version", 1},
      {"seed", seed},
      {"duration_s", duration_s},
      {"patch_length_m", kPatchLength},
      {"terrains", {"asphalt", "concrete", "grass", "gravel"}},
      {"stretches", st},
      {"nuisances", nuisances},
      {"sensors",
       {{"accelerometer",
         {{"file", "accel.npy"},
          {"t_file", "accel_t.npy"},
          {"rate_hz", accel_hz},
          {"units", "m/s^2, body (sprung mass) vertical acceleration"},
          {"lateral_m", accel_lateral_m},
          {"footprint_m", 0.0},
          {"quarter_car", {{"ks", 63.3}, {"kt", 653.0}, {"cs", 6.0}, {"mu", 0.15}}}}},
        {"gps",
         {{"file", "gps_speed.npy"},
          {"t_file", "gps_t.npy"},
          {"xy_file", "gps_xy.npy"},
          {"rate_hz", gps_hz},
          {"units", "m/s; x, y in m"}}},
        {"lrf_down", lrf_json(down_geo, "lrf_down", 50.0)},
        {"lrf_fwd", lrf_json(fwd_geo, "lrf_fwd", 75.0)},
        {"camera",
         {{"file", "camera.npy"},
          {"t_file", "camera_t.npy"},
          {"png_dir", "camera"},
          {"fps", 30.0},
          {"width", camera_width},
          {"height", camera_height},
          {"pixel_m", camera_pixel_m},
          {"footprint_m", camera_footprint_m},
          {"rows", "row 0 ahead, column 0 left"}}}}},
      {"truth",
       {{"t_file", "truth_t.npy"},
        {"s_file", "truth_s.npy"},
        {"terrain_file", "truth_terrain.npy"},
        {"rate_hz", 100.0},
        {"meaning",
         "path position (m) of the reference point (rear axle) and the terrain under it"}}},
  };
}

void write_drive(const DriveLog& log, const std::string& dir, bool write_png) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) fail(dir, "cannot create directory: " + ec.message());
  auto path = [&](const std::string& name) { return (fs::path(dir) / name).string(); };
  auto w1 = [&](const std::string& name, const auto& v) {
    using T = typename std::decay_t<decltype(v)>::value_type;
    io::write_npy<T>(path(name), std::span<const T>(v), {v.size()});
  };
  auto w2 = [&](const std::string& name, const auto& v, size_t cols) {
    using T = typename std::decay_t<decltype(v)>::value_type;
    io::write_npy<T>(path(name), std::span<const T>(v), {v.size() / cols, cols});
  };
  w1("accel_t.npy", log.accel_t);
  w1("accel.npy", log.accel);
  w1("gps_t.npy", log.gps_t);
  w1("gps_speed.npy", log.gps_speed);
  w2("gps_xy.npy", log.gps_xy, 2);
  w1("lrf_down_t.npy", log.lrf_down_t);
  w2("lrf_down.npy", log.lrf_down, size_t(log.down_geo.beams));
  w1("lrf_fwd_t.npy", log.lrf_fwd_t);
  w2("lrf_fwd.npy", log.lrf_fwd, size_t(log.fwd_geo.beams));
  w1("camera_t.npy", log.camera_t);
  size_t frame = size_t(log.camera_width) * size_t(log.camera_height);
  io::write_npy<uint8_t>(
      path("camera.npy"), log.camera,
      {log.camera.size() / frame, size_t(log.camera_height), size_t(log.camera_width)});
  w1("truth_t.npy", log.truth_t);
  w1("truth_s.npy", log.truth_s);
  w1("truth_terrain.npy", log.truth_terrain);
  if (write_png) {
    fs::create_directories(path("camera"), ec);
    for (size_t f = 0; f < log.camera_t.size(); ++f) {
      io::GrayImage img{log.camera_width, log.camera_height,
                        std::vector<uint8_t>(log.camera.begin() + f * frame,
                                             log.camera.begin() + (f + 1) * frame)};
      char name[32];
      std::snprintf(name, sizeof name, "camera/%06zu.png", f);
      io::write_png(path(name), img);
    }
  }
  std::ofstream m(path("manifest.json"));
  m << log.manifest().dump(2) << "\n";
  if (!m) fail(path("manifest.json"), "cannot write");
}

DriveLog read_drive(const std::string& dir) {
  std::string mpath = (fs::path(dir) / "manifest.json").string();
  if (!fs::is_directory(dir)) fail(dir, "not a directory");
  if (!fs::exists(mpath))
    fail(mpath, "missing: not a drive directory (vkterrain simulate drive writes one)");
  nlohmann::json m;
  try {
    std::ifstream in(mpath);
    m = nlohmann::json::parse(in);
  } catch (const std::exception& e) {
    fail(mpath, std::string("not valid JSON: ") + e.what());
  }
  if (!m.is_object() || m.value("format", "") != "vkterrain-drive")
    fail(mpath, "not a vkterrain-drive manifest");
  if (!m.contains("sensors") || !m["sensors"].is_object()) fail(mpath, "no 'sensors'");
  const auto& s = m["sensors"];
  for (const char* k : {"accelerometer", "gps", "lrf_down", "lrf_fwd", "camera"})
    if (!s.contains(k) || !s[k].is_object()) fail(mpath, std::string("sensor '") + k + "' missing");

  DriveLog log;
  log.seed = m.value("seed", uint64_t(0));
  if (m.contains("nuisances") && m["nuisances"].is_object()) log.nuisances = m["nuisances"];
  log.duration_s = number(m, "duration_s", mpath);
  log.accel_hz = number(s["accelerometer"], "rate_hz", mpath);
  log.accel_lateral_m = number(s["accelerometer"], "lateral_m", mpath);
  log.gps_hz = number(s["gps"], "rate_hz", mpath);
  log.down_geo = lrf_from_json(s["lrf_down"], mpath);
  log.fwd_geo = lrf_from_json(s["lrf_fwd"], mpath);
  log.camera_width = int(number(s["camera"], "width", mpath));
  log.camera_height = int(number(s["camera"], "height", mpath));
  log.camera_pixel_m = number(s["camera"], "pixel_m", mpath);
  log.camera_footprint_m = number(s["camera"], "footprint_m", mpath);
  if (log.camera_width < 8 || log.camera_height < 8 || log.camera_width > 4096 ||
      log.camera_height > 4096)
    fail(mpath, "implausible camera size");
  if (m.contains("stretches") && m["stretches"].is_array()) {
    for (const auto& j : m["stretches"]) {
      Stretch st;
      st.start_m = number(j, "start_m", mpath);
      st.end_m = number(j, "end_m", mpath);
      st.terrain = int32_t(number(j, "terrain_id", mpath));
      st.gd_n0 = j.value("gd_n0_m3", 0.0);
      st.texture_rms = j.value("texture_rms_m", 0.0);
      st.target_kmh = j.value("target_kmh", 0.0);
      st.stop_at_m = j.value("stop_at_m", -1.0);
      log.stretches.push_back(st);
    }
  }

  log.accel = read_array<float>(dir, "accel.npy", {0});
  log.accel_t = read_array<double>(dir, "accel_t.npy", {0});
  check_times(dir, "accel_t.npy", log.accel_t, log.accel.size());
  log.gps_speed = read_array<float>(dir, "gps_speed.npy", {0});
  log.gps_t = read_array<double>(dir, "gps_t.npy", {0});
  check_times(dir, "gps_t.npy", log.gps_t, log.gps_speed.size());
  log.gps_xy = read_array<float>(dir, "gps_xy.npy", {log.gps_speed.size(), 2});
  log.lrf_down_t = read_array<double>(dir, "lrf_down_t.npy", {0});
  std::vector<float> d = read_array<float>(dir, "lrf_down.npy", {0, size_t(log.down_geo.beams)});
  check_times(dir, "lrf_down_t.npy", log.lrf_down_t, d.size() / size_t(log.down_geo.beams));
  log.lrf_fwd_t = read_array<double>(dir, "lrf_fwd_t.npy", {0});
  std::vector<float> f = read_array<float>(dir, "lrf_fwd.npy", {0, size_t(log.fwd_geo.beams)});
  check_times(dir, "lrf_fwd_t.npy", log.lrf_fwd_t, f.size() / size_t(log.fwd_geo.beams));
  log.camera_t = read_array<double>(dir, "camera_t.npy", {0});
  log.camera = read_array<uint8_t>(dir, "camera.npy",
                                   {0, size_t(log.camera_height), size_t(log.camera_width)});
  check_times(dir, "camera_t.npy", log.camera_t,
              log.camera.size() / (size_t(log.camera_width) * log.camera_height));
  log.truth_t = read_array<double>(dir, "truth_t.npy", {0});
  log.truth_s = read_array<double>(dir, "truth_s.npy", {log.truth_t.size()});
  log.truth_terrain = read_array<int32_t>(dir, "truth_terrain.npy", {log.truth_t.size()});
  check_times(dir, "truth_t.npy", log.truth_t, log.truth_s.size());
  for (size_t i = 0; i < log.truth_terrain.size(); ++i)
    if (log.truth_terrain[i] < -1 || log.truth_terrain[i] >= kTerrainCount)
      fail((fs::path(dir) / "truth_terrain.npy").string(),
           "terrain id " + std::to_string(log.truth_terrain[i]) + " out of range");
  for (float r : d)
    if (r < 0) fail((fs::path(dir) / "lrf_down.npy").string(), "negative range");
  for (float r : f)
    if (r < 0) fail((fs::path(dir) / "lrf_fwd.npy").string(), "negative range");
  log.lrf_down = std::move(d);
  log.lrf_fwd = std::move(f);
  return log;
}

}  // namespace vkt::fusion
