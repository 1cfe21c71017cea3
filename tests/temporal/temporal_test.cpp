// SPDX-License-Identifier: Apache-2.0
// Terrain over a drive (host/temporal): the pose readers and their faults, the scrolling store
// (placement, carving, age, bounded size), the simulated drive, and the CPU and Vulkan labels
// of a fused drive, bit-identical on lavapipe.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include "host/grid/class_model.h"
#include "host/io/npy.h"
#include "host/io/point_cloud.h"
#include "host/io/scan_list.h"
#include "host/io/sequence.h"
#include "host/mrf/terrain_classifier.h"
#include "host/sim/scan_sim.h"
#include "host/temporal/drive_map.h"
#include "host/temporal/drive_poses.h"
#include "host/temporal/temporal_fusion.h"
#include "tests/support/vk_test.h"

namespace vkt {
namespace {

using io::Point;
using io::Pose;

void write_text(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

std::string thrown(auto&& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

Pose yaw_pose(double yaw, double x, double y, double z) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  return {{c, -s, 0, x, s, c, 0, y, 0, 0, 1, z}};
}

TEST(Sequence, ParsesPosesAndRefusesBadLines) {
  auto p = io::parse_poses("1 0 0 1 0 1 0 2 0 0 1 3\n0 -1 0 0 1 0 0 0 0 0 1 0\n\n", "p.txt");
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0].t(1), 2.0);
  EXPECT_EQ(p[1].r(0, 1), -1.0);
  EXPECT_EQ(thrown([] { io::parse_poses("1 0 0 1 0 1 0 2 0 0 1\n", "p.txt"); }),
            "p.txt: line 1: expected 12 numbers (a row-major 3 x 4 pose), got 11");
  EXPECT_EQ(thrown([] { io::parse_poses("1 0 0 1 0 1 0 2 0 0 1 x\n", "p.txt"); }),
            "p.txt: line 1: not a number: 'x'");
  EXPECT_EQ(
      thrown([] { io::parse_poses("1 0 0 0 0 1 0 0 0 0 1 0\n2 0 0 0 0 2 0 0 0 0 2 0", "p"); }),
      "p: line 2: not rigid: R^T R differs from I by 3");
  EXPECT_EQ(thrown([] { io::parse_poses("-1 0 0 0 0 1 0 0 0 0 1 0", "p"); }),
            "p: line 1: not rigid: det R is -1, not 1 (a reflection)");
  EXPECT_EQ(
      thrown([] { io::parse_poses("1 0 0 0 0 1 0 0 0 0 1 0\n\n1 0 0 0 0 1 0 0 0 0 1 0", "p"); }),
      "p: line 2: empty line");
  EXPECT_EQ(thrown([] { io::parse_poses("", "p"); }), "p: no poses in it");
  EXPECT_EQ(thrown([] { io::parse_poses("1 0 0 nan 0 1 0 0 0 0 1 0", "p"); }),
            "p: line 1: a number that is not finite");
}

TEST(Sequence, CalibTrAndTheCameraConvention) {
  EXPECT_EQ(thrown([] { io::parse_calib_tr("P0: 1 2 3\n", "calib.txt"); }),
            "calib.txt: no Tr: line (the velodyne to camera-0 transform)");
  EXPECT_EQ(thrown([] { io::parse_calib_tr("Tr: 1 0 0\n", "calib.txt"); }),
            "calib.txt: line 1 (Tr:): expected 12 numbers (a row-major 3 x 4 pose), got 3");
  // A sequence folder: camera poses P_k; sensor-to-world = inv(Tr) P_k Tr.
  const std::string dir = test::temp_dir("sequence_convention");
  const Pose tr{{0, -1, 0, 0.1, 0, 0, -1, -0.2, 1, 0, 0, -0.3}};
  const Pose t = yaw_pose(0.3, 4, -2, 0.5);
  const Pose p = io::compose(tr, io::compose(t, io::inverse(tr)));
  auto line = [](const Pose& q) {
    std::string s;
    for (double v : q.m) s += std::to_string(v) + " ";
    return s + "\n";
  };
  write_text(dir + "/poses.txt", line(Pose{}) + line(p));
  EXPECT_EQ(thrown([&] { io::read_sequence_poses(dir); }),
            dir + "/calib.txt: missing (a sequence folder's poses need its Tr: line)");
  write_text(dir + "/calib.txt", "P0: 1 0 0 0 0 1 0 0 0 0 1 0\nTr: " + line(tr));
  auto poses = io::read_sequence_poses(dir);
  ASSERT_EQ(poses.size(), 2u);
  for (size_t k = 0; k < 12; ++k) EXPECT_NEAR(poses[1].m[k], t.m[k], 1e-5) << k;
  EXPECT_EQ(io::frame_number(dir + "/velodyne/000012.bin"), 12u);
  EXPECT_NE(thrown([] { io::frame_number("scan_a.bin"); }).find("no frame number"),
            std::string::npos);
}

TEST(DrivePoses, CountsAndMissingPoses) {
  const std::string dir = test::temp_dir("drive_poses");
  std::filesystem::create_directories(dir + "/velodyne");
  for (int k = 0; k < 3; ++k)
    io::write_point_cloud(dir + "/velodyne/00000" + std::to_string(k) + ".bin",
                          io::PointCloud{{1, 2, 3, 0}});
  const auto jobs = io::expand_scans({dir});
  EXPECT_EQ(thrown([&] { temporal::drive_poses(jobs); }),
            jobs[0].path +
                ": no poses for it (a sequence folder's poses.txt and calib.txt, or "
                "--poses FILE)");
  write_text(dir + "/two.txt", "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 1 0 1 0 0 0 0 1 0\n");
  EXPECT_EQ(thrown([&] { temporal::drive_poses(jobs, dir + "/two.txt"); }),
            dir + "/two.txt: 2 poses for 3 scans (one a line, in order)");
  write_text(dir + "/poses.txt", "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 1 0 1 0 0 0 0 1 0\n");
  write_text(dir + "/calib.txt", "Tr: 1 0 0 0 0 1 0 0 0 0 1 0\n");
  EXPECT_EQ(
      thrown([&] { temporal::drive_poses(jobs); }),
      (std::filesystem::path(dir) / "poses.txt").string() + ": no line for frame 2 (it has 2)");
}

// A flat patch of ground points around (cx, cy) in the sensor frame, z = -h.
io::PointCloud ground_patch(float cx, float cy, float h, int n) {
  io::PointCloud c;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      c.push_back({cx + 0.1f * float(i - n / 2), cy + 0.1f * float(j - n / 2), -h, 0.3f});
  return c;
}

TEST(TemporalFusion, EarlierPointsMoveIntoTheCurrentFrame) {
  grid::GridSpec g;
  temporal::TemporalFusion f({}, g);
  const io::PointCloud a = ground_patch(10, 0, 1.7f, 10);
  auto out = f.fuse(a, Pose{});
  EXPECT_EQ(out.size(), a.size());  // nothing stored before
  // One metre on and turned by 90 degrees: the patch is now 9 m to the right (y = -9).
  const io::PointCloud b = ground_patch(-5, 5, 1.7f, 4);
  out = f.fuse(b, yaw_pose(std::numbers::pi / 2, 1, 0, 0));
  ASSERT_EQ(f.stats().fused, out.size() - b.size());
  ASSERT_GT(f.stats().fused, 0u);
  for (size_t i = b.size(); i < out.size(); ++i) {
    EXPECT_NEAR(out[i].x, 0.0f, 0.6f);
    EXPECT_NEAR(out[i].y, -9.0f, 0.6f);
    EXPECT_NEAR(out[i].z, -1.7f, 1e-5f);
  }
  for (size_t i = 0; i < b.size(); ++i) EXPECT_EQ(out[i].x, b[i].x);  // the scan leads
}

// --temporal-range: stored points beyond the range are kept in the store but not given to the
// classifier; within it nothing changes.
TEST(TemporalFusion, UseRangeKeepsFarPointsOutOfTheClassifier) {
  grid::GridSpec g;
  temporal::TemporalOptions o;
  o.use_range_m = 20.0f;
  temporal::TemporalFusion near(o, g), all({}, g);
  io::PointCloud a = ground_patch(10, 0, 1.7f, 10);
  const io::PointCloud far = ground_patch(30, 10, 1.7f, 10);
  a.insert(a.end(), far.begin(), far.end());
  near.fuse(a, Pose{});
  all.fuse(a, Pose{});
  const io::PointCloud b = ground_patch(-5, 5, 1.7f, 4);
  const auto kept = near.fuse(b, yaw_pose(0.1, 1, 0, 0));
  const std::vector<Point> within(kept.begin(), kept.end());
  const auto every = all.fuse(b, yaw_pose(0.1, 1, 0, 0));
  size_t inside = 0;
  for (size_t i = b.size(); i < every.size(); ++i)
    inside += std::hypot(every[i].x, every[i].y) <= 20.0f;
  ASSERT_GT(inside, 0u);
  EXPECT_GT(every.size() - b.size(), inside);  // some beyond 20 m without the range
  ASSERT_EQ(within.size() - b.size(), inside);
  for (size_t i = b.size(); i < within.size(); ++i)
    EXPECT_LE(std::hypot(within[i].x, within[i].y), 20.0f);
  o.use_range_m = 0.0f;
  EXPECT_EQ(thrown([&] { temporal::TemporalFusion(o, g); }),
            "temporal: use range must be > 0 m (inf: the whole grid)");
  o.use_range_m = NAN;
  EXPECT_EQ(thrown([&] { temporal::TemporalFusion(o, g); }),
            "temporal: use range must be > 0 m (inf: the whole grid)");
}

TEST(TemporalFusion, FreeSpaceCarvesAndAgeForgets) {
  grid::GridSpec g;
  temporal::TemporalOptions o;
  o.max_age = 3;
  temporal::TemporalFusion f(o, g);
  // Frame 1: a car's side 10 m ahead (points 0.5 .. 1.5 m above the road at -1.7 m) and the
  // road under it, in one world cell.
  io::PointCloud car{{10.1f, 0.1f, -1.7f, 0}, {10.1f, 0.2f, -0.2f, 0}, {10.2f, 0.1f, -0.7f, 0}};
  f.fuse(car, Pose{});
  // Frame 2: the car has gone; beams in its direction now reach a wall 30 m ahead (elevation
  // bins of the car's points), and nothing returns from its cell.
  io::PointCloud wall{{30.3f, 0.3f, -0.6f, 0}, {30.6f, 0.6f, -2.1f, 0}, {30.3f, 0.3f, 0.9f, 0}};
  auto out = f.fuse(wall, Pose{});
  EXPECT_EQ(f.stats().carved, 2u);         // the two car points the beams passed through
  ASSERT_EQ(out.size(), wall.size() + 1);  // the road point (lowest of its cell) stays
  EXPECT_FLOAT_EQ(out.back().z, -1.7f);
  // Without carving every stored point comes back.
  o.carve = false;
  temporal::TemporalFusion keep(o, g);
  keep.fuse(car, Pose{});
  EXPECT_EQ(keep.fuse(wall, Pose{}).size(), wall.size() + car.size());
  // Age (max_age 3 frames): the road point of frame 1 comes back in frames 3 and 4, not in 5.
  auto has_road = [](std::span<const Point> pts) {
    for (const Point& p : pts)
      if (std::abs(p.x - 10.1f) < 1e-4f && p.z == -1.7f) return true;
    return false;
  };
  io::PointCloud far{{-40, -40, -1.7f, 0}};
  EXPECT_TRUE(has_road(f.fuse(far, Pose{})));
  EXPECT_TRUE(has_road(f.fuse(far, Pose{})));
  EXPECT_FALSE(has_road(f.fuse(far, Pose{})));
  EXPECT_GE(f.stats().aged, 1u);
}

// fill_below counted in the world cell or in the sensor cell: the world cell [10, 10.5) m seen
// from 0.25 m further on straddles two sensor cells, and the scan's two returns lie in one.
TEST(TemporalFusion, FillRuleWorldOrSensorCell) {
  grid::GridSpec g;
  const io::PointCloud before{{10.1f, 0.1f, -1.7f, 0}, {10.4f, 0.1f, -1.7f, 0}};
  const io::PointCloud now{{10.2f, 0.1f, -1.7f, 0}, {10.2f, 0.2f, -1.7f, 0}};  // world x 10.45
  const Pose on = yaw_pose(0, 0.25, 0, 0);
  auto fused_with = [&](temporal::FillRule rule) {
    temporal::TemporalOptions o;
    o.fill_in = rule;
    temporal::TemporalFusion f(o, g);
    f.fuse(before, Pose{});
    const auto out = f.fuse(now, on);
    return std::vector<Point>(out.begin() + std::ptrdiff_t(now.size()), out.end());
  };
  EXPECT_TRUE(fused_with(temporal::FillRule::World).empty());  // the world cell has 2 returns
  EXPECT_TRUE(fused_with(temporal::FillRule::Both).empty());
  const auto sensor = fused_with(temporal::FillRule::Sensor);
  ASSERT_EQ(sensor.size(), 1u);  // x 9.85: the sensor cell [9.5, 10) the scan left empty
  EXPECT_NEAR(sensor[0].x, 9.85f, 1e-5f);
}

TEST(TemporalFusion, BadOptionsAndPoses) {
  grid::GridSpec g;
  temporal::TemporalOptions o;
  o.extent_m = 100;  // less than the 100 m grid's diagonal
  EXPECT_NE(thrown([&] { temporal::TemporalFusion(o, g); }).find("must cover the grid"),
            std::string::npos);
  o = {};
  o.points_per_cell = 0;
  EXPECT_EQ(thrown([&] { temporal::TemporalFusion(o, g); }),
            "temporal: points per cell must be in [1, 64]");
  temporal::TemporalFusion f({}, g);
  io::PointCloud one{{1, 1, 1, 0}};
  EXPECT_NE(thrown([&] {
              f.fuse(one, Pose{{2, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0}});
            }).find("temporal: the pose is not rigid"),
            std::string::npos);
}

TEST(TemporalFusion, MemoryIsFixedOverALongDrive) {
  grid::GridSpec g;
  temporal::TemporalOptions o;
  temporal::TemporalFusion f(o, g);
  const size_t bytes = f.store_bytes();
  const int w = int(std::ceil(o.extent_m / g.cell_m));
  const size_t capacity = size_t(w) * size_t(w) * size_t(o.points_per_cell);
  const io::PointCloud patch = ground_patch(0, 0, 1.7f, 40);  // 4 x 4 m under the vehicle
  io::PointCloud scan = patch;
  for (int k = 0; k < 400; ++k) {  // 5 m a frame: 2 km, the store scrolls over it many times
    for (size_t i = 0; i < scan.size(); ++i) scan[i].x = patch[i].x + float(k % 7);
    auto out = f.fuse(scan, yaw_pose(0.01 * k, 5.0 * k, 0, 0));
    EXPECT_LE(f.stats().stored, capacity);
    EXPECT_LE(out.size(), scan.size() + capacity);
  }
  EXPECT_EQ(f.store_bytes(), bytes);
}

TEST(DriveMap, WorldCellsAndFiles) {
  grid::GridSpec g;
  g.size_m = 10, g.cell_m = 1;
  temporal::DriveMap map(g);
  std::vector<uint8_t> labels(100, 3);
  labels[0] = 2;   // row 0 col 0: x = 4.5, y = 4.5 in the sensor frame
  labels[99] = 0;  // x = -4.5, y = -4.5
  map.add(labels, 10, 10, yaw_pose(0, 100, 0, 0));
  EXPECT_EQ(map.cells(), 2u);
  const std::string dir = test::temp_dir("drive_map");
  map.write(dir);
  io::NpyArray a = io::read_npy(dir + "/labels.npy");
  ASSERT_EQ(a.shape, (std::vector<size_t>{10, 10}));  // x 95 .. 104, y -5 .. 4
  EXPECT_EQ(a.bytes[0 * 10 + 9], 2);                  // top row: y = 4, right: x = 104
  EXPECT_EQ(a.bytes[9 * 10 + 0], 0);                  // bottom row: y = -5, left: x = 95
  std::ifstream yaml(dir + "/map.yaml");
  std::string text((std::istreambuf_iterator<char>(yaml)), {});
  EXPECT_NE(text.find("origin: [95, -5, 0.0]"), std::string::npos) << text;
  EXPECT_TRUE(std::filesystem::exists(dir + "/map.pgm"));
  temporal::DriveMap empty(g);
  EXPECT_NE(thrown([&] { empty.write(dir + "/e"); }).find("the drive map is empty"),
            std::string::npos);
}

// --map-out with --layers: the frame's cell layers follow its labels into the world cells,
// heights moved into the world frame (here: the pose raises the sensor 2 m).
TEST(DriveMap, LayersInWorldHeights) {
  grid::GridSpec g;
  g.size_m = 10, g.cell_m = 1;
  temporal::DriveMap map(g, 20000, true);
  std::vector<uint8_t> labels(100, 3);
  labels[0] = 2, labels[99] = 0;
  mrf::CellLayers l;
  l.ground_height.assign(100, std::numeric_limits<float>::quiet_NaN());
  l.max_height.assign(100, std::numeric_limits<float>::quiet_NaN());
  l.point_count.assign(100, 0);
  l.ground_height[0] = -1.5f, l.max_height[0] = 0.25f, l.point_count[0] = 7;
  l.max_height[99] = -1.75f, l.point_count[99] = 3;  // no ground near: NaN stays NaN
  map.add(labels, 10, 10, yaw_pose(0, 100, 0, 2), &l);
  const std::string dir = test::temp_dir("drive_map_layers");
  map.write(dir);
  const std::vector<float> ground = io::read_npy_as<float>(dir + "/ground_height.npy", nullptr);
  const std::vector<float> top = io::read_npy_as<float>(dir + "/max_height.npy", nullptr);
  const std::vector<int32_t> count = io::read_npy_as<int32_t>(dir + "/point_count.npy", nullptr);
  ASSERT_EQ(ground.size(), 100u);
  EXPECT_FLOAT_EQ(ground[9], 0.5f);  // row 0 col 9: the obstacle cell, -1.5 + 2
  EXPECT_FLOAT_EQ(top[9], 2.25f);
  EXPECT_EQ(count[9], 7);
  EXPECT_TRUE(std::isnan(ground[90]));  // the road cell had no ground height
  EXPECT_FLOAT_EQ(top[90], 0.25f);
  EXPECT_EQ(count[90], 3);
  EXPECT_TRUE(std::isnan(ground[50]));  // never labelled
  EXPECT_EQ(count[50], 0);
  EXPECT_THROW(map.add(labels, 10, 10, Pose{}), std::logic_error);
}

sim::DriveSimOptions small_drive(int frames) {
  sim::DriveSimOptions d;
  d.scan.scene = "urban";
  d.scan.azimuth_steps = 256;
  d.frames = frames;
  d.speed_mps = 10;
  return d;
}

TEST(SimulatedDrive, PosesLabelsAndAMover) {
  int seen = 0;
  size_t moving = 0;
  sim::simulate_drive(small_drive(4), [&](const sim::DriveFrame& f) {
    EXPECT_EQ(f.index, seen++);
    EXPECT_EQ(f.labels.size(), f.points.size());
    EXPECT_GT(f.points.size(), 5000u);
    EXPECT_NEAR(f.pose[3], 1.0 * f.index, 1e-4);  // 1 m a frame along the street (x)
    EXPECT_TRUE(io::rigid_error(Pose{f.pose}).empty());
    for (uint32_t l : f.labels) moving += l == 252;
  });
  EXPECT_EQ(seen, 4);
  EXPECT_GT(moving, 0u);  // the car driving the other way
  sim::DriveSimOptions bad = small_drive(0);
  EXPECT_EQ(thrown([&] { sim::simulate_drive(bad, [](const sim::DriveFrame&) {}); }),
            "frames must be 1 .. 100000");
}

// The same drive given as a sequence folder (camera poses + Tr) and as a --poses file of
// sensor-to-world poses: the same poses, and the same fused labels.
TEST(SimulatedDrive, BothPoseFormsAgree) {
  const std::string dir = test::temp_dir("sim_drive");
  ASSERT_EQ(sim::write_simulated_drive(dir, small_drive(3)), 3);
  const auto jobs = io::expand_scans({dir});
  const auto a = temporal::drive_poses(jobs),
             b = temporal::drive_poses(jobs, dir + "/sensor_poses.txt");
  ASSERT_EQ(a.pose.size(), 3u);
  for (size_t k = 0; k < 3; ++k)
    for (size_t i = 0; i < 12; ++i) EXPECT_NEAR(a.pose[k].m[i], b.pose[k].m[i], 1e-6);
  mrf::ClassifierOptions o;
  o.mrf.schedule.max_sweeps = 10;
  mrf::TerrainClassifier cpu(nullptr, grid::ClassModel::builtin(), o);
  temporal::TemporalFusion fa({}, o.grid), fb({}, o.grid);
  for (size_t k = 0; k < 3; ++k) {
    const io::PointCloud scan = io::read_point_cloud(jobs[k].path);
    const auto ra = cpu.classify(fa.fuse(scan, a.pose[k])).labels;
    const std::vector<uint8_t> la(ra.begin(), ra.end());
    const auto rb = cpu.classify(fb.fuse(scan, b.pose[k])).labels;
    EXPECT_EQ(la, std::vector<uint8_t>(rb.begin(), rb.end())) << k;
    if (k > 0) {
      EXPECT_GT(fa.stats().fused, 0u);
    }
  }
}

// Item 7: the fused points go through the same classifier, so the Vulkan path's labels are the
// CPU reference's, bit for bit, on lavapipe (fresh simulated drive, 4 frames, fused > 0).
class TemporalVulkan : public test::VulkanTest {};

TEST_F(TemporalVulkan, FusedLabelsBitIdenticalToTheCpu) {
  mrf::ClassifierOptions o;
  o.mrf.schedule.max_sweeps = 20;
  o.max_points = 1 << 16;
  mrf::TerrainClassifier cpu(nullptr, grid::ClassModel::builtin(), o);
  mrf::TerrainClassifier gpu(&ctx(), grid::ClassModel::builtin(), o);
  temporal::TemporalFusion fusion({}, o.grid);
  sim::DriveSimOptions d = small_drive(4);
  d.scan.seed = 27;
  size_t fused = 0;
  sim::simulate_drive(d, [&](const sim::DriveFrame& f) {
    const auto points = fusion.fuse(f.points, Pose{f.pose});
    fused += fusion.stats().fused;
    ASSERT_LE(points.size(), o.max_points);
    const auto c = cpu.classify(points).labels;
    const std::vector<uint8_t> want(c.begin(), c.end());
    const auto g = gpu.classify(points).labels;
    EXPECT_EQ(want, std::vector<uint8_t>(g.begin(), g.end())) << "frame " << f.index;
  });
  EXPECT_GT(fused, 0u);
}

}  // namespace
}  // namespace vkt
