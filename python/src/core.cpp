// SPDX-License-Identifier: Apache-2.0
// vkterrain.devices(), read_points(), write_outputs() and expand_scans(): the module's file and
// device calls.
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <cstring>

#include "host/io/point_cloud.h"
#include "host/io/remission.h"
#include "host/io/scan_list.h"
#include "host/mrf/atomic_outputs.h"
#include "host/temporal/drive_poses.h"
#include "python/src/bindings.h"

namespace vkt::py {
namespace {

pb::list devices() {
  int chosen = -1;
  std::vector<DeviceInfo> list;
  {
    pb::gil_scoped_release release;
    list = Context::list_devices(&chosen);  // throws NoVulkanError without a loader or driver
  }
  pb::list out;
  for (const auto& d : list) {
    pb::dict e;
    e["index"] = d.index;
    e["name"] = d.name;
    e["type"] = d.type;
    e["driver"] = d.driver;
    e["api_version"] = d.api_version;
    e["subgroup_size"] = d.subgroup_size;
    e["shared_memory_bytes"] = d.shared_memory_bytes;
    e["timestamps"] = d.timestamps;
    e["chosen"] = d.index == chosen;
    out.append(e);
  }
  return out;
}

pb::array_t<float> read_points(const std::string& path, bool drop_invalid) {
  require_file(path);
  io::PointCloud cloud;
  try {
    pb::gil_scoped_release release;
    cloud = io::read_point_cloud(path, drop_invalid);
    io::normalise_remission(cloud);  // intensity on KITTI's 0..1 scale, as the CLI reads it
  } catch (const std::runtime_error& e) {
    throw pb::value_error(e.what());  // "<path>: <what is wrong>": bad content, not a bad device
  }
  pb::array_t<float> a({pb::ssize_t(cloud.size()), pb::ssize_t(4)});
  std::memcpy(a.mutable_data(), cloud.data(), cloud.size() * sizeof(io::Point));
  return a;
}

pb::dict write_outputs(const std::string& dir, pb::handle labels, float cell) {
  auto l = checked_array<uint8_t>(labels, "labels", 2);
  if (!(cell > 0)) bad_argument("cell", "must be > 0 m");
  const uint8_t* p = l.data();
  for (pb::ssize_t i = 0; i < l.size(); ++i)
    if (p[i] > 3) bad_argument("labels", "class id " + std::to_string(p[i]) + " is not 0..3");
  mrf::OutputPaths paths;
  {
    pb::gil_scoped_release release;
    paths = mrf::write_label_outputs_atomic(dir, {p, size_t(l.size())}, int(l.shape(0)),
                                            int(l.shape(1)), cell);
  }
  pb::dict d;
  d["labels_npy"] = paths.npy;
  d["labels_png"] = paths.png;
  d["map_pgm"] = paths.pgm;
  d["map_yaml"] = paths.yaml;
  return d;
}

// The scans of the paths as classify takes them (io::expand_scans); ValueError for a bad one.
std::vector<io::ScanJob> scan_jobs(const std::vector<std::filesystem::path>& paths) {
  std::vector<std::string> args;
  for (const auto& p : paths) {
    args.push_back(p.string());
    require_file(args.back());
  }
  try {
    return io::expand_scans(args);
  } catch (const std::invalid_argument& e) {
    throw pb::value_error(e.what());
  }
}

pb::list expand_scans(const std::vector<std::filesystem::path>& paths) {
  const std::vector<io::ScanJob> jobs = scan_jobs(paths);
  pb::list out;
  for (const auto& j : jobs) out.append(pb::make_tuple(j.path, j.stem));
  return out;
}

// [(pose 4 x 4 float64, drive)] for the scans of expand_scans(paths), as classify --temporal
// takes them (host/temporal/drive_poses.h); RuntimeError names the file of a bad pose.
pb::list drive_poses(const std::vector<std::filesystem::path>& paths, const std::string& poses) {
  const std::vector<io::ScanJob> jobs = scan_jobs(paths);
  const temporal::DrivePoses d = temporal::drive_poses(jobs, poses);
  pb::list out;
  for (size_t k = 0; k < jobs.size(); ++k) {
    pb::array_t<double> a({pb::ssize_t(4), pb::ssize_t(4)});
    double* m = a.mutable_data();
    std::copy(d.pose[k].m.begin(), d.pose[k].m.end(), m);
    m[12] = m[13] = m[14] = 0, m[15] = 1;
    out.append(pb::make_tuple(a, d.drive[k]));
  }
  return out;
}

}  // namespace

void register_core(pb::module_& m) {
  m.def("devices", &devices,
        "Every Vulkan device of every installed driver, as `vkterrain devices` lists them.\n\n"
        "Returns a list of dicts: index, name, type (discrete, integrated, virtual, cpu), driver,\n"
        "api_version, subgroup_size, shared_memory_bytes, timestamps, and chosen (the device\n"
        "the default rule picks: discrete > integrated > virtual > CPU, or VKTERRAIN_DEVICE).\n"
        "Raises RuntimeError naming the missing Debian package when there is no Vulkan loader\n"
        "or driver.");
  m.def("read_points", &read_points, pb::arg("path"), pb::arg("drop_invalid") = false,
        "Reads a point cloud: KITTI .bin, PCD (ascii, binary, binary_compressed) or .npy.\n\n"
        "Returns an (N, 4) float32 array x, y, z, intensity (metres, sensor frame: x forward,\n"
        "y left, z up; intensity 0 where the file has none). The array owns its memory.\n"
        "Raises FileNotFoundError for a missing file and ValueError naming the file for a\n"
        "truncated or malformed one, or for NaN/Inf points (drop_invalid=True skips those).");
  m.def("_validation_message_count", &Context::validation_message_count,
        "Validation-layer messages seen by any context of this process (the tests check 0).");
  m.def("write_outputs", &write_outputs, pb::arg("dir"), pb::arg("labels"), pb::arg("cell") = 0.5f,
        "Writes what `vkterrain classify` writes for a label grid into `dir`: labels.npy,\n"
        "labels.png, map.pgm and map.yaml (the ROS map_server pair, `cell` metres a pixel).\n\n"
        "Each file is written under a temporary name and renamed into place, labels.npy last,\n"
        "so that no partial file is ever visible. `labels`: (rows, cols) uint8 class ids 0..3,\n"
        "a square grid. Returns the paths as a dict.");
  m.def("expand_scans", &expand_scans, pb::arg("paths"),
        "The scans that `vkterrain classify SCAN...` reads for these paths, as [(path, stem)]:\n"
        "a file is itself; a directory gives its .bin, .pcd and .npy files sorted by name; a\n"
        "SemanticKITTI sequence folder (one holding velodyne/) its velodyne/ scans. Each stem\n"
        "names an output folder (DIR/<stem>/).\n\n"
        "Raises FileNotFoundError for a missing path and ValueError for a directory without\n"
        "scans or two scans with the same stem.");
  m.def("drive_poses", &drive_poses, pb::arg("paths"), pb::arg("poses") = "",
        "The sensor-to-world pose of every scan of expand_scans(paths), as `classify --temporal`\n"
        "takes them (host/temporal/README.md): [(pose, drive)], pose a 4 x 4 float64 array\n"
        "(a sequence folder's poses.txt through calib.txt's Tr:, or line k of the file `poses`\n"
        "for the k-th scan), drive the number of the sequence folder (scans of different ones\n"
        "are different drives). Raises RuntimeError naming the file of a missing or bad pose.");
}

}  // namespace vkt::py
