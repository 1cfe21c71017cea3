// SPDX-License-Identifier: Apache-2.0
// ros/core: the PointCloud2 reader (any field order, point step, datatype, byte order,
// organised or not; malformed clouds refused with their kind) and the node's core (one
// classifier, occupancy values and orientation, labelled cloud, a malformed cloud skipped and
// reported once). No ROS needed: the core has no ROS type.
#include <gtest/gtest.h>

#include <algorithm>
#include <thread>
#include <bit>
#include <cmath>
#include <cstring>
#include <random>

#include "host/grid/class_model.h"
#include "host/mrf/terrain_classifier.h"
#include "host/sim/scan_sim.h"
#include "ros/core/cloud2.h"
#include "ros/core/node_core.h"
#include "ros/core/node_settings.h"
#include "ros/core/transform.h"
#include "host/temporal/temporal_fusion.h"

namespace vkt::ros {
namespace {

// A cloud built field by field: each field's name, datatype and offset, written in the given
// byte order, so a test states its layout the way a driver would.
struct Builder {
  std::vector<Cloud2Field> fields;
  uint32_t point_step = 0, width = 0, height = 1, row_pad = 0;
  bool big = false;
  std::vector<uint8_t> data;

  void add(const std::string& name, uint32_t offset, uint8_t type) {
    fields.push_back({name, offset, type, 1});
  }
  template <typename T>
  void put(uint8_t* p, T v) const {
    uint8_t b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    if (big) std::reverse(b, b + sizeof(T));
    std::memcpy(p, b, sizeof(T));
  }
  void put_value(uint8_t* p, uint8_t type, double v) const {
    switch (type) {
      case kInt8: put(p, int8_t(v)); break;
      case kUInt8: put(p, uint8_t(v)); break;
      case kInt16: put(p, int16_t(v)); break;
      case kUInt16: put(p, uint16_t(v)); break;
      case kInt32: put(p, int32_t(v)); break;
      case kUInt32: put(p, uint32_t(v)); break;
      case kFloat32: put(p, float(v)); break;
      default: put(p, v); break;
    }
  }
  // values[k][f]: point k's value of fields[f].
  void fill(const std::vector<std::vector<double>>& values) {
    const uint32_t row_step = width * point_step + row_pad;
    data.assign(size_t(row_step) * height, 0xAB);  // padding bytes are never read as values
    for (size_t k = 0; k < values.size(); ++k) {
      uint8_t* p = data.data() + (k / width) * row_step + (k % width) * point_step;
      for (size_t f = 0; f < fields.size(); ++f)
        put_value(p + fields[f].offset, fields[f].datatype, values[k][f]);
    }
  }
  Cloud2View view() const {
    Cloud2View v;
    v.height = height;
    v.width = width;
    v.point_step = point_step;
    v.row_step = width * point_step + row_pad;
    v.is_bigendian = big;
    v.fields = fields.data();
    v.field_count = fields.size();
    v.data = data.data();
    v.size = data.size();
    return v;
  }
};

std::vector<io::Point> random_points(size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-40.0f, 40.0f), z(-2.0f, 3.0f), i(0.0f, 1.0f);
  std::vector<io::Point> p(n);
  for (auto& q : p) q = {u(rng), u(rng), z(rng), i(rng)};
  return p;
}

TEST(Cloud2, AnyFieldOrderPointStepAndByteOrder) {
  const auto pts = random_points(257, 3);
  for (bool big : {false, true}) {
    // intensity first, then z, padding, y, x: point step 32, float32 throughout.
    Builder b;
    b.big = big;
    b.point_step = 32;
    b.width = uint32_t(pts.size());
    b.add("intensity", 0, kFloat32);
    b.add("z", 4, kFloat32);
    b.add("y", 16, kFloat32);
    b.add("x", 24, kFloat32);
    b.add("t", 28, kFloat32);  // another field: ignored
    std::vector<std::vector<double>> v;
    for (const auto& p : pts) v.push_back({p.intensity, p.z, p.y, p.x, 0.5});
    b.fill(v);
    io::Scan s;
    CloudError e = cloud2_to_scan(b.view(), s);
    ASSERT_FALSE(e) << e.text;
    ASSERT_EQ(s.points.size(), pts.size());
    for (size_t k = 0; k < pts.size(); ++k) {
      EXPECT_EQ(std::memcmp(&s.points[k], &pts[k], sizeof(io::Point)), 0) << k << " big " << big;
    }
    EXPECT_TRUE(s.ring.empty());
    EXPECT_EQ(s.rows, 0u);
  }
}

TEST(Cloud2, OtherDatatypesRingAndNoIntensity) {
  // x, y float64; z float32; ring uint16; no intensity (read as 0). Point step 22 (unaligned).
  const auto pts = random_points(64, 5);
  Builder b;
  b.point_step = 22;
  b.width = uint32_t(pts.size());
  b.add("x", 0, kFloat64);
  b.add("y", 8, kFloat64);
  b.add("ring", 16, kUInt16);
  b.add("z", 18, kFloat32);
  std::vector<std::vector<double>> v;
  for (size_t k = 0; k < pts.size(); ++k)
    v.push_back({double(pts[k].x), double(pts[k].y), double(k % 64), pts[k].z});
  b.fill(v);
  io::Scan s;
  ASSERT_FALSE(cloud2_to_scan(b.view(), s));
  ASSERT_EQ(s.points.size(), pts.size());
  ASSERT_EQ(s.ring.size(), pts.size());
  for (size_t k = 0; k < pts.size(); ++k) {
    EXPECT_EQ(s.points[k].x, pts[k].x);
    EXPECT_EQ(s.points[k].z, pts[k].z);
    EXPECT_EQ(s.points[k].intensity, 0.0f);
    EXPECT_EQ(s.ring[k], k % 64);
  }
  // An integer intensity (uint8, as some drivers send it) is read as its value.
  Builder c;
  c.point_step = 13;
  c.width = 2;
  c.add("x", 0, kFloat32);
  c.add("y", 4, kFloat32);
  c.add("z", 8, kFloat32);
  c.add("intensity", 12, kUInt8);
  c.fill({{1, 2, 3, 200}, {4, 5, 6, 7}});
  ASSERT_FALSE(cloud2_to_scan(c.view(), s));
  EXPECT_EQ(s.points[0].intensity, 200.0f);
  EXPECT_EQ(s.points[1].intensity, 7.0f);
}

TEST(Cloud2, OrganisedCloudDropsNoReturnsAndTakesRowsAsRings) {
  Builder b;
  b.point_step = 16;
  b.width = 4;
  b.height = 3;
  b.row_pad = 8;  // row_step larger than width x point_step: allowed
  b.add("x", 0, kFloat32);
  b.add("y", 4, kFloat32);
  b.add("z", 8, kFloat32);
  b.add("intensity", 12, kFloat32);
  const double nan = std::nan("");
  std::vector<std::vector<double>> v;
  for (int k = 0; k < 12; ++k) v.push_back({1.0 + k, 2, -1, 0.1});
  v[1] = {nan, nan, nan, 0};  // PCL's no-return
  v[6] = {0, 0, 0, 0};        // a driver's no-return
  v[9] = {1, 1, 1, nan};      // a finite point with a NaN intensity: invalid
  b.fill(v);
  io::Scan s;
  ASSERT_FALSE(cloud2_to_scan(b.view(), s));
  EXPECT_EQ(s.points.size(), 9u);
  EXPECT_EQ(s.no_returns, 2u);
  EXPECT_EQ(s.invalid, 1u);
  EXPECT_EQ(s.file_points, 12u);
  EXPECT_EQ(s.rows, 3u);
  EXPECT_EQ(s.cols, 4u);
  const std::vector<uint16_t> rings = {0, 0, 0, 1, 1, 1, 2, 2, 2};
  EXPECT_EQ(s.ring, rings);
  EXPECT_EQ(s.points[1].x, 3.0f);  // point 1 was dropped: point 2 follows point 0
}

Builder good_cloud() {
  Builder b;
  b.point_step = 16;
  b.width = 3;
  b.add("x", 0, kFloat32);
  b.add("y", 4, kFloat32);
  b.add("z", 8, kFloat32);
  b.add("intensity", 12, kFloat32);
  b.fill({{1, 2, 3, 0}, {4, 5, 6, 0}, {7, 8, 9, 0}});
  return b;
}

CloudFault fault_of(const Builder& b, std::string* text = nullptr) {
  io::Scan s;
  s.points.push_back({1, 1, 1, 1});  // a fault leaves the scan empty
  CloudError e = cloud2_to_scan(b.view(), s);
  EXPECT_TRUE(s.points.empty());
  if (text) *text = e.text;
  return e.fault;
}

TEST(Cloud2, MalformedCloudsAreRefusedWithTheirReason) {
  std::string text;
  Builder b = good_cloud();
  b.fields.erase(b.fields.begin() + 2);  // no z
  EXPECT_EQ(fault_of(b, &text), CloudFault::MissingField);
  EXPECT_EQ(text, "no z field");

  b = good_cloud();
  b.point_step = 12;  // intensity at 12 needs 16 bytes
  b.data.resize(36);
  EXPECT_EQ(fault_of(b, &text), CloudFault::StepTooSmall);
  EXPECT_NE(text.find("intensity at 12 needs 16"), std::string::npos) << text;

  b = good_cloud();
  b.width = 4;  // 4 x 1 points of 16 bytes, but 48 bytes of data
  EXPECT_EQ(fault_of(b, &text), CloudFault::SizeMismatch);
  EXPECT_NE(text.find("width x height 4 x 1"), std::string::npos) << text;
  b = good_cloud();
  b.height = 2;
  EXPECT_EQ(fault_of(b), CloudFault::SizeMismatch);
  b = good_cloud();
  b.data.pop_back();
  EXPECT_EQ(fault_of(b), CloudFault::SizeMismatch);
  b = good_cloud();
  b.width = 0x80000000u;  // products that overflow 32 bits do not wrap
  b.point_step = 16;
  EXPECT_EQ(fault_of(b), CloudFault::SizeMismatch);

  b = good_cloud();
  b.fields[0].datatype = 9;
  EXPECT_EQ(fault_of(b), CloudFault::BadField);
  b = good_cloud();
  b.fields[1].count = 0;
  EXPECT_EQ(fault_of(b), CloudFault::BadField);
  b = good_cloud();
  b.fields[3].name = "ring";  // a float ring
  EXPECT_EQ(fault_of(b), CloudFault::BadField);

  b = good_cloud();
  b.fields[3] = {"ring", 12, kInt32, 1};
  b.fill({{1, 2, 3, 5}, {4, 5, 6, -1}, {7, 8, 9, 2}});
  EXPECT_EQ(fault_of(b, &text), CloudFault::BadRing);
  EXPECT_EQ(text, "ring -1 is no beam number (0..65535)");

  b = good_cloud();
  b.fill({{0, 0, 0, 0}, {0, 0, 0, 0}, {0, 0, 0, 0}});
  EXPECT_EQ(fault_of(b), CloudFault::NoReturns);
  b = good_cloud();
  b.width = 0;
  b.data.clear();
  EXPECT_EQ(fault_of(b), CloudFault::NoReturns);
}

TEST(Cloud2, LabelledCloudLayout) {
  const auto pts = random_points(5, 9);
  const std::vector<uint8_t> labels = {0, 1, 2, 3, 4};
  std::vector<uint8_t> data;
  labelled_cloud(pts, labels, data);
  ASSERT_EQ(data.size(), 5 * kLabelledPointStep);
  // Read back through the reader itself: the node's output is a valid cloud of the same points.
  Cloud2View v;
  v.height = 1;
  v.width = 5;
  v.point_step = kLabelledPointStep;
  v.row_step = 5 * kLabelledPointStep;
  v.fields = labelled_fields();
  v.field_count = kLabelledFieldCount;
  v.data = data.data();
  v.size = data.size();
  io::Scan s;
  ASSERT_FALSE(cloud2_to_scan(v, s));
  for (size_t k = 0; k < 5; ++k) {
    EXPECT_EQ(std::memcmp(&s.points[k], &pts[k], 16), 0);
    EXPECT_EQ(data[k * kLabelledPointStep + 16], labels[k]);
  }
}

TEST(Occupancy, ValuesAndOrientation) {
  EXPECT_EQ(occupancy_of(0), 0);
  EXPECT_EQ(occupancy_of(1), 50);
  EXPECT_EQ(occupancy_of(2), 100);
  EXPECT_EQ(occupancy_of(3), -1);
  // A point ahead-left lands in the grid's row r, col c; in the OccupancyGrid it is the cell
  // i = floor((x + half) / cell) along x, j = floor((y + half) / cell) along y.
  grid::GridSpec g{20.0f, 0.5f};
  const int n = g.cells_per_side();
  const float half = g.half_extent();
  for (auto [x, y] : {std::pair{7.3f, 4.1f}, {-9.9f, 0.2f}, {0.1f, -6.6f}}) {
    std::vector<uint8_t> labels(size_t(n) * n, 3);
    const int64_t cell = grid::cell_index(g, x, y);
    ASSERT_GE(cell, 0);
    labels[size_t(cell)] = 2;
    std::vector<int8_t> occ;
    occupancy_from_labels(labels, n, n, occ);
    const int i = int(std::floor((x + half) / g.cell_m)),
              j = int(std::floor((y + half) / g.cell_m));
    EXPECT_EQ(occ[size_t(j) * n + i], 100) << x << "," << y;
    EXPECT_EQ(std::count(occ.begin(), occ.end(), int8_t(100)), 1);
  }
  std::vector<int8_t> occ;
  EXPECT_THROW(occupancy_from_labels(std::vector<uint8_t>(6), 2, 3, occ), std::invalid_argument);
}

TEST(NodeSettings, ParametersAreCheckedByTheOptionTable) {
  NodeSettings s;
  set_node_setting(s, "backend", "cpu");
  set_node_setting(s, "grid_size", "40");
  set_node_setting(s, "cell", "0.25");
  set_node_setting(s, "point_labels", "false");
  set_node_setting(s, "sensor", "hdl64e-s2");
  EXPECT_EQ(s.backend, "cpu");
  EXPECT_EQ(s.values.grid_size, 40.0f);
  EXPECT_FALSE(s.point_labels);
  for (auto [name, text] : {std::pair{"backend", "gpu"},
                            {"grid_size", "5"},
                            {"cell", "x"},
                            {"device", "-2"},
                            {"point_labels", "yes"},
                            {"sensor", "lidar"},
                            {"temporal", "on"},
                            {"odom_frame", ""},
                            {"tf_wait", "-1"},
                            {"tf_wait", "nan"},
                            {"posterior_sweeps", "2.5"},
                            {"posterior_sweeps", "10001"},
                            {"posterior_temperature", "-1"},
                            {"warm_threads", "yes"},
                            {"no_such", "1"}}) {
    try {
      set_node_setting(s, name, text);
      ADD_FAILURE() << name << " " << text << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_EQ(std::string(e.what()).rfind(name, 0), 0u) << e.what();
    }
  }
}

// The cloud as a driver would send it: x, y, z, intensity float32, unorganised.
Builder cloud_of(const std::vector<io::Point>& pts) {
  Builder b;
  b.point_step = 16;
  b.width = uint32_t(pts.size());
  b.add("x", 0, kFloat32);
  b.add("y", 4, kFloat32);
  b.add("z", 8, kFloat32);
  b.add("intensity", 12, kFloat32);
  std::vector<std::vector<double>> v;
  for (const auto& p : pts) v.push_back({p.x, p.y, p.z, p.intensity});
  b.fill(v);
  return b;
}

TEST(NodeCore, GridsEqualTheClassifiersAndMalformedCloudsAreSkippedOnce) {
  sim::ScanSimOptions so;
  so.seed = 4;
  const sim::SimulatedScan scan = sim::simulate_scan(so);
  NodeSettings s;
  s.backend = "cpu";
  s.values.model = "sim";
  NodeCore core(s);
  // The reference: the library classifier on the same points with the same options.
  const grid::ClassModel model = grid::ClassModel::builtin();
  mrf::ClassifierOptions o = mrf::classifier_options(s.values, model);
  o.max_points = scan.points.size();
  o.point_labels = true;
  mrf::TerrainClassifier ref(nullptr, model, o);
  const mrf::ScanResult& want = ref.classify(scan.points);
  std::vector<int8_t> want_occ;
  occupancy_from_labels(want.labels, want.rows, want.cols, want_occ);

  const Builder good = cloud_of(scan.points);
  Builder bad = good;
  bad.fields.erase(bad.fields.begin() + 2);  // no z
  CloudError e;
  for (int round = 0; round < 2; ++round) {
    EXPECT_EQ(core.process(bad.view(), &e), nullptr);
    EXPECT_EQ(e.fault, CloudFault::MissingField);
    EXPECT_EQ(core.first_of_kind(e), round == 0);           // logged the first time only
    const NodeOutput* out = core.process(good.view(), &e);  // and the node goes on
    ASSERT_NE(out, nullptr) << e.text;
    EXPECT_EQ(out->cells, want.rows);
    EXPECT_TRUE(std::equal(out->occupancy, out->occupancy + want_occ.size(), want_occ.begin()));
    ASSERT_EQ(out->point_count, scan.points.size());
    for (size_t k = 0; k < out->point_count; k += 97)
      EXPECT_EQ(out->points[k * kLabelledPointStep + 16], want.point_labels[k]) << k;
    EXPECT_EQ(out->origin_m[0], -50.0f);
  }
  EXPECT_EQ(core.skipped(), 2u);
  EXPECT_EQ(core.backend(), "cpu");
}

// The CPU threads woken per cloud (warm_threads) or not (the default): the same grids and point
// labels as the classifier's, on two threads and on one; the classify call's parts reported.
TEST(NodeCore, WarmThreadsOnOrOffGiveTheClassifiersLabels) {
  sim::ScanSimOptions so;
  so.seed = 9;
  const sim::SimulatedScan scan = sim::simulate_scan(so);
  const Builder cloud = cloud_of(scan.points);
  NodeSettings s;
  s.backend = "cpu";
  s.values.model = "sim";
  const grid::ClassModel model = grid::ClassModel::builtin();
  mrf::ClassifierOptions o = mrf::classifier_options(s.values, model);
  o.max_points = scan.points.size();
  o.point_labels = true;
  o.cpu_threads = 1;
  mrf::TerrainClassifier ref(nullptr, model, o);
  const mrf::ScanResult& want = ref.classify(scan.points);
  std::vector<int8_t> want_occ;
  occupancy_from_labels(want.labels, want.rows, want.cols, want_occ);
  for (const char* threads : {"2", "1"}) {
    for (bool warm : {true, false}) {
      NodeSettings w = s;
      w.warm_threads = warm;
      set_node_setting(w, "cpu_threads", threads);
      NodeCore core(w);
      for (int k = 0; k < 3; ++k) {
        CloudError e;
        const NodeOutput* out = core.process(cloud.view(), &e);
        ASSERT_NE(out, nullptr) << e.text;
        EXPECT_TRUE(std::equal(out->occupancy, out->occupancy + want_occ.size(), want_occ.begin()))
            << threads << " threads, warm " << warm << ", cloud " << k;
        ASSERT_EQ(out->point_count, want.point_labels.size());
        for (size_t i = 0; i < out->point_count; ++i)
          ASSERT_EQ(out->points[i * kLabelledPointStep + 16], want.point_labels[i]) << i;
        const auto& p = out->classify_parts;
        EXPECT_GT(p.features_ms, 0);
        EXPECT_GT(p.sweeps_ms, 0);
        EXPECT_LE(p.frame_ms + p.features_ms + p.energy_ms + p.sweeps_ms + p.point_labels_ms,
                  out->classify_ms + 1e-3);
      }
    }
  }
  NodeSettings d;
  EXPECT_FALSE(d.warm_threads);  // the default: off (perf/results/ros.md)
  set_node_setting(d, "warm_threads", "true");
  EXPECT_TRUE(d.warm_threads);
}

TEST(NodeCore, CpuThreadsDefaultLeavesACoreToTheGraph) {
  const unsigned cores = std::thread::hardware_concurrency();
  const int want = cores > 1 ? int(cores - 1) : 1;
  EXPECT_EQ(NodeCore(Parameters{{"backend", "cpu"}, {"model", "sim"}}).cpu_threads(), want);
  EXPECT_EQ(NodeCore(Parameters{{"backend", "cpu"}, {"model", "sim"}, {"cpu_threads", "0"}})
                .cpu_threads(),
            want);
  for (const char* given : {"1", "3"})
    EXPECT_EQ(NodeCore(Parameters{{"backend", "cpu"}, {"model", "sim"}, {"cpu_threads", given}})
                  .cpu_threads(),
              std::stoi(given));
  EXPECT_ANY_THROW(NodeCore(Parameters{{"backend", "cpu"}, {"cpu_threads", "-1"}}));
}

TEST(NodeCore, BadParametersFailAtConstruction) {
  EXPECT_ANY_THROW(NodeCore(Parameters{{"backend", "cpu"}, {"model", "/no/such/model.json"}}));
  try {
    NodeCore core(Parameters{{"backend", "cpu"}, {"grid_sise", "40"}});
    ADD_FAILURE() << "an unknown parameter was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "grid_sise: no such parameter");
  }
  const auto names = parameter_names();
  for (const char* n :
       {"backend", "device", "model", "grid_size", "cell", "sensor", "layers", "warm_threads"})
    EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
}

TEST(NodeSettings, TemporalAndPosteriorParameters) {
  NodeSettings s;
  EXPECT_FALSE(s.temporal);
  EXPECT_EQ(s.odom_frame, "odom");
  set_node_setting(s, "temporal", "true");
  set_node_setting(s, "odom_frame", "map");
  set_node_setting(s, "tf_wait", "0.25");
  set_node_setting(s, "posterior_sweeps", "8");
  set_node_setting(s, "posterior_temperature", "1");
  EXPECT_TRUE(s.temporal);
  EXPECT_EQ(s.odom_frame, "map");
  EXPECT_DOUBLE_EQ(s.tf_wait_s, 0.25);
  EXPECT_EQ(s.posterior_sweeps, 8);
  EXPECT_EQ(s.posterior_temperature, 1.0f);
}

// Fresh random rotations: the quaternion of a pose gives back the pose (to rounding), and a
// quaternion not of unit length is normalised; a zero one gives NaNs (refused as not rigid).
TEST(Transform, PoseAndQuaternionRoundTrip) {
  std::mt19937 rng(std::random_device{}());
  std::normal_distribution<double> g(0, 1);
  for (int k = 0; k < 1000; ++k) {
    RigidTransform t;
    double n = 0;
    for (double& q : t.rotation) q = g(rng), n += q * q;
    for (double& q : t.rotation) q *= (k % 2 ? 3.0 : 1.0) / std::sqrt(n);  // odd: length 3
    for (double& x : t.translation) x = 100 * g(rng);
    double m[12], back_m[12];
    pose_of(t, m);
    io::Pose p;
    std::copy(m, m + 12, p.m.begin());
    ASSERT_EQ(io::rigid_error(p), "") << k;
    const RigidTransform back = transform_of(m);
    pose_of(back, back_m);
    for (int i = 0; i < 12; ++i) ASSERT_NEAR(back_m[i], m[i], 1e-12) << k << " " << i;
    EXPECT_GE(back.rotation[3], 0.0);
    for (int i = 0; i < 3; ++i) EXPECT_EQ(back.translation[i], t.translation[i]);
  }
  RigidTransform zero;
  zero.rotation[3] = 0;
  double m[12];
  pose_of(zero, m);
  EXPECT_TRUE(std::isnan(m[0]));
}

// With temporal, each cloud's grid is the temporal fusion's (host/temporal) with the library
// classifier, frame after frame; a cloud without a pose is classified alone and leaves the store
// as it was (the next frame fuses as if that cloud had not come).
// The store's options as parameters (temporal_max_age, ...): classify's defaults, or others
// given, and the node fuses as host/temporal's fusion with those options.
void expect_temporal_equals_the_fusion(const Parameters& store) {
  sim::ScanSimOptions so;
  so.seed = 7;
  const sim::SimulatedScan scan = sim::simulate_scan(so);
  NodeSettings s;
  s.backend = "cpu";
  s.values.model = "sim";
  s.temporal = true;
  for (const auto& [name, text] : store) set_node_setting(s, name, text);
  NodeCore core(s);
  const grid::ClassModel model = grid::ClassModel::builtin();
  mrf::ClassifierOptions o = mrf::classifier_options(s.values, model);
  o.max_points = 4 * scan.points.size();
  o.point_labels = true;
  mrf::TerrainClassifier ref(nullptr, model, o);
  temporal::TemporalFusion fusion(s.temporal_options, o.grid);
  Builder b = cloud_of(scan.points);
  for (int k = 0; k < 5; ++k) {
    RigidTransform t;  // forward 0.7 m a frame, turning a little
    t.translation[0] = 0.7 * k;
    t.rotation[2] = std::sin(0.01 * k);
    t.rotation[3] = std::cos(0.01 * k);
    const bool posed = k != 2;
    CloudError e;
    const NodeOutput* out = core.process(b.view(), &e, posed ? &t : nullptr);
    ASSERT_NE(out, nullptr) << e.text;
    io::Pose p;
    pose_of(t, p.m.data());
    const std::span<const io::Point> input =
        posed ? fusion.fuse(scan.points, p) : std::span<const io::Point>(scan.points);
    const mrf::ScanResult& want = ref.classify(input);
    std::vector<int8_t> want_occ;
    occupancy_from_labels(want.labels, want.rows, want.cols, want_occ);
    EXPECT_EQ(out->fused, posed) << k;
    EXPECT_EQ(out->fused_points, posed ? fusion.stats().fused : 0u) << k;
    if (k > 2) {
      EXPECT_GT(out->fused_points, 0u) << k;
    }
    ASSERT_TRUE(std::equal(want_occ.begin(), want_occ.end(), out->occupancy)) << k;
    ASSERT_EQ(out->point_count, scan.points.size()) << k;  // the cloud's own points only
    for (size_t i = 0; i < out->point_count; ++i)
      ASSERT_EQ(out->points[i * kLabelledPointStep + 16], want.point_labels[i]) << k << " " << i;
  }
}

TEST(NodeCore, TemporalEqualsTheFusionAndACloudWithoutAPoseIsAlone) {
  expect_temporal_equals_the_fusion({});  // classify --temporal's defaults
  expect_temporal_equals_the_fusion({{"temporal_max_age", "2"},
                                     {"temporal_fill_below", "6"},
                                     {"temporal_fill_in", "world"},
                                     {"temporal_points", "3"},
                                     {"temporal_carve", "false"}});
}

TEST(NodeSettings, TheTemporalStoresOptions) {
  NodeSettings s;
  EXPECT_EQ(s.temporal_options.max_age, temporal::TemporalOptions{}.max_age);  // classify's
  set_node_setting(s, "temporal_max_age", "3");
  set_node_setting(s, "temporal_fill_below", "5");
  set_node_setting(s, "temporal_fill_in", "both");
  set_node_setting(s, "temporal_points", "16");
  set_node_setting(s, "temporal_carve", "false");
  EXPECT_EQ(s.temporal_options.max_age, 3);
  EXPECT_EQ(s.temporal_options.fill_below, 5);
  EXPECT_EQ(s.temporal_options.fill_in, temporal::FillRule::Both);
  EXPECT_EQ(s.temporal_options.points_per_cell, 16);
  EXPECT_FALSE(s.temporal_options.carve);
  for (auto [name, text] : {std::pair{"temporal_max_age", "0"},
                            {"temporal_max_age", "1.5"},
                            {"temporal_fill_below", "65536"},
                            {"temporal_fill_in", "sideways"},
                            {"temporal_points", "65"},
                            {"temporal_carve", "maybe"}}) {
    try {
      set_node_setting(s, name, text);
      ADD_FAILURE() << name << " " << text << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_EQ(std::string(e.what()).rfind(name, 0), 0u) << e.what();
    }
  }
}

}  // namespace
}  // namespace vkt::ros
