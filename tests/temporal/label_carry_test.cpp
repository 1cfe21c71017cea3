// SPDX-License-Identifier: Apache-2.0
// The previous labels as a prior (host/temporal/label_carry.h): a cell without own returns takes
// its world cell's remembered label through the pose; labels of cells with own returns never
// change; a remembered label gives way after max_age frames and is never re-remembered from a
// carried copy; the store's size is fixed; bad grids, poses and options are refused.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "host/grid/grid_spec.h"
#include "host/io/point_cloud.h"
#include "host/io/sequence.h"
#include "host/temporal/label_carry.h"

namespace vkt {
namespace {

using io::Point;
using io::Pose;

constexpr uint8_t kRoad = 0, kRough = 1, kObstacle = 2, kUnknown = 3;

Pose moved(double x, double y) { return {{1, 0, 0, x, 0, 1, 0, y, 0, 0, 1, 0}}; }

struct Frame {
  std::vector<Point> scan;
  std::vector<uint8_t> labels;
};

// A frame of the default 200 x 200 grid: every cell unknown, `returns` points at sensor (x, y)
// labelled `label` there.
Frame frame_with(const grid::GridSpec& g, float x, float y, int returns, uint8_t label) {
  const int n = g.cells_per_side();
  Frame f{{}, std::vector<uint8_t>(size_t(n) * n, kUnknown)};
  for (int k = 0; k < returns; ++k) f.scan.push_back({x, y, -1.5f, 0.f});
  if (returns) f.labels[size_t(grid::cell_index(g, x, y))] = label;
  return f;
}

size_t cell(const grid::GridSpec& g, float x, float y) { return size_t(grid::cell_index(g, x, y)); }

TEST(LabelCarry, RemembersWellSeenCellsAndCarriesThemThroughThePose) {
  const grid::GridSpec g;
  temporal::LabelCarry carry({}, g);
  Frame f0 = frame_with(g, 20.2f, 5.2f, 5, kObstacle);  // 5 own returns >= strong (4)
  auto out0 = carry.apply(f0.labels, 200, 200, f0.scan, moved(0, 0));
  EXPECT_EQ(carry.stats().remembered, 1u);
  EXPECT_EQ(carry.stats().carried, 0u);
  EXPECT_EQ(std::vector<uint8_t>(out0.begin(), out0.end()), f0.labels);
  // Driven 10 m forward: the place is 10 m closer; the frame has no returns there.
  Frame f1 = frame_with(g, -20.f, -20.f, 6, kRoad);
  auto out1 = carry.apply(f1.labels, 200, 200, f1.scan, moved(10, 0));
  EXPECT_EQ(out1[cell(g, 10.2f, 5.2f)], kObstacle);
  EXPECT_EQ(out1[cell(g, 20.2f, 5.2f)], kUnknown);  // no longer there
  EXPECT_EQ(out1[cell(g, -20.f, -20.f)], kRoad);    // own returns: the classifier's label
  EXPECT_EQ(carry.stats().carried, 1u);
}

TEST(LabelCarry, CellsWithOwnReturnsKeepTheirLabelAndWeakCellsAreNotRemembered) {
  const grid::GridSpec g;
  temporal::LabelCarry carry({}, g);
  Frame f0 = frame_with(g, 12.2f, -3.2f, 4, kObstacle);
  carry.apply(f0.labels, 200, 200, f0.scan, moved(0, 0));
  Frame f1 = frame_with(g, 12.2f, -3.2f, 1, kRough);  // one own return: the scan speaks for it
  auto out1 = carry.apply(f1.labels, 200, 200, f1.scan, moved(0, 0));
  EXPECT_EQ(out1[cell(g, 12.2f, -3.2f)], kRough);
  EXPECT_EQ(carry.stats().remembered, 0u);  // 1 return < strong: not remembered
  Frame f2 = frame_with(g, 30.f, 30.f, 5, kRoad);
  auto out2 = carry.apply(f2.labels, 200, 200, f2.scan, moved(0, 0));
  EXPECT_EQ(out2[cell(g, 12.2f, -3.2f)], kObstacle);  // frame 0's, still within max_age
}

TEST(LabelCarry, ALabelGivesWayAfterMaxAgeAndIsNotRenewedByItsCopies) {
  const grid::GridSpec g;
  temporal::LabelCarryOptions o;
  o.max_age = 3;
  temporal::LabelCarry carry(o, g);
  Frame f0 = frame_with(g, 8.2f, 8.2f, 4, kRough);
  carry.apply(f0.labels, 200, 200, f0.scan, moved(0, 0));
  Frame empty = frame_with(g, 0.f, 0.f, 0, kUnknown);
  for (int age = 1; age <= 5; ++age) {  // carried at ages 1..3 (never renewed), then forgotten
    auto out = carry.apply(empty.labels, 200, 200, empty.scan, moved(0, 0));
    EXPECT_EQ(out[cell(g, 8.2f, 8.2f)], age <= 3 ? kRough : kUnknown) << "age " << age;
  }
  carry.apply(f0.labels, 200, 200, f0.scan, moved(0, 0));
  carry.reset();  // a new drive forgets
  auto out = carry.apply(empty.labels, 200, 200, empty.scan, moved(0, 0));
  EXPECT_EQ(out[cell(g, 8.2f, 8.2f)], kUnknown);
}

// drivable-first: a remembered road or rough label replaces the classifier's, a remembered
// obstacle only fills a cell the classifier left unknown; any: both replace.
TEST(LabelCarry, DrivableFirstKeepsTheClassifiersLabelAgainstARememberedObstacle) {
  const grid::GridSpec g;
  for (auto rule :
       {temporal::LabelCarryOptions::Rule::Any, temporal::LabelCarryOptions::Rule::DrivableFirst}) {
    temporal::LabelCarryOptions o;
    o.rule = rule;
    temporal::LabelCarry carry(o, g);
    Frame f0 = frame_with(g, 10.2f, 2.2f, 4, kObstacle);
    for (int k = 0; k < 4; ++k) f0.scan.push_back({-10.2f, 2.2f, -1.5f, 0.f});
    f0.labels[cell(g, -10.2f, 2.2f)] = kRoad;
    Frame f1 = frame_with(g, 10.2f, 2.2f, 0, kUnknown);  // no own returns anywhere
    carry.apply(f0.labels, 200, 200, f0.scan, moved(0, 0));
    f1.labels[cell(g, 10.2f, 2.2f)] = kRough;      // fused points said rough
    f1.labels[cell(g, -10.2f, 2.2f)] = kObstacle;  // fused points said obstacle
    auto out = carry.apply(f1.labels, 200, 200, f1.scan, moved(0, 0));
    const bool any = rule == temporal::LabelCarryOptions::Rule::Any;
    EXPECT_EQ(out[cell(g, 10.2f, 2.2f)], any ? kObstacle : kRough);
    EXPECT_EQ(out[cell(g, -10.2f, 2.2f)], kRoad);
    carry.reset();
    carry.apply(f0.labels, 200, 200, f0.scan, moved(0, 0));
    f1.labels[cell(g, 10.2f, 2.2f)] = kUnknown;  // no input at all: the obstacle fills it
    out = carry.apply(f1.labels, 200, 200, f1.scan, moved(0, 0));
    EXPECT_EQ(out[cell(g, 10.2f, 2.2f)], kObstacle);
  }
}

TEST(LabelCarry, TheStoreScrollsAndKeepsItsSize) {
  const grid::GridSpec g;
  temporal::LabelCarry carry({}, g);
  const size_t bytes = carry.store_bytes();
  Frame f = frame_with(g, 1.2f, 1.2f, 4, kObstacle);
  for (int k = 0; k < 400; ++k) {  // 2 km: the store wraps about 13 times
    auto out = carry.apply(f.labels, 200, 200, f.scan, moved(5.0 * k, 0));
    // 5 m back from here is where the last frame's obstacle was; a slot reused for another
    // world cell never gives that cell's label to this one.
    EXPECT_EQ(out[cell(g, -3.8f, 1.2f)], k ? kObstacle : kUnknown) << k;
    EXPECT_EQ(out[cell(g, 6.2f, 1.2f)], kUnknown) << k;
  }
  EXPECT_EQ(carry.store_bytes(), bytes);
}

TEST(LabelCarry, BadGridsPosesAndOptions) {
  const grid::GridSpec g;
  temporal::LabelCarry carry({}, g);
  Frame f = frame_with(g, 1.2f, 1.2f, 4, kObstacle);
  EXPECT_THROW(carry.apply(f.labels, 100, 400, f.scan, moved(0, 0)), std::invalid_argument);
  EXPECT_THROW(carry.apply(std::span(f.labels).first(10), 200, 200, f.scan, moved(0, 0)),
               std::invalid_argument);
  const Pose scaled{{2, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0}};
  EXPECT_THROW(carry.apply(f.labels, 200, 200, f.scan, scaled), std::invalid_argument);
  temporal::LabelCarryOptions o;
  o.strong_returns = 0;
  EXPECT_THROW(temporal::LabelCarry(o, g), std::invalid_argument);
  o = {};
  o.max_age = 0;
  EXPECT_THROW(temporal::LabelCarry(o, g), std::invalid_argument);
  o = {};
  o.extent_m = 100.0f;  // less than the 100 m grid's diagonal
  EXPECT_THROW(temporal::LabelCarry(o, g), std::invalid_argument);
  o = {};
  o.extent_m = NAN;
  EXPECT_THROW(temporal::LabelCarry(o, g), std::invalid_argument);
}

}  // namespace
}  // namespace vkt
