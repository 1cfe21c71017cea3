// SPDX-License-Identifier: Apache-2.0
// The cell features of pipeline A: one row each, in the order of a cell's values (count first).
// Everything that names, counts or describes the features reads this table: the feature count
// of the buffers and of the shaders (specialization constant 3 of every cell_features* shader),
// the energy's minimum-count rule (host/mrf energy.h feature_min_count), the class models and
// recipes (names checked against it), `vkterrain features cells --list` and its help.
// Adding a feature: host/grid/README.md "Adding a cell feature".
//
// What each feature is (the exact definitions, which both backends compute bit for bit, are in
// cell_features.h "EXACT MOMENTS" and host/grid/README.md):
//   count                   number of points in the cell
//   mean_height             mean z (m, sensor frame)
//   height_std              population standard deviation of z: sqrt(sum (z - mean)^2 / n)
//   height_range            max z - min z
//   height_disturbance      "local height disturbance" (000 cites its ref. [12] for it; we take
//                           the usual reading: roughness left after removing the local slope):
//                           RMS residual of z about a least-squares plane z = m + a dx + b dy
//                           through the cell's points (dx, dy from the points' mean x, y),
//                           ridge-regularised with lambda = n * (0.05 m)^2 on a and b so that
//                           the collinear points of one scan ring give a stable, flat fit.
//   max_step                largest |mean_height - mean_height of an 8-neighbour| over the
//                           occupied neighbours (cells outside the grid are not neighbours).
//   height_above_ground     max z of the cell - the lowest min z over the occupied cells of the
//                           (2r+1) x (2r+1) window centred on it (the cell included, cells
//                           outside the grid left out), r = GridSpec::ground_window_cells()
//                           (default 1.5 m: 3 cells of 0.5 m, a 3.5 m window). Sparse returns on
//                           a rock or a bush look flat to features 2..5; this one sees them stand
//                           above the ground around them.
//   height_above_neighbours max z of the cell - the mean min z of its occupied 8-neighbours
//                           (inside the grid; 0 without one): the height above the local ground
//                           without the window minimum's pull towards ditches and downhill.
//   remission_mean          mean remission of the cell's points, each quantised to R = round(255 r)
//                           (r clamped to [0, 1], NaN as 0: KITTI's scale); NaN for every
//                           occupied cell of a scan without remission (has_remission() false):
//                           a feature the scan cannot have, left out of the energy and training.
//   remission_neighbourhood mean remission of the points of the occupied cells of the 3 x 3
//                           block centred on the cell (inside the grid): sparse far cells borrow
//                           their neighbours' returns. NaN without remission.
//   range                   horizontal distance of the cell's centre from the sensor (m): lets a
//                           model's mixtures follow what changes with range (remission falls
//                           with the incidence angle, returns thin out).
//   height_above_local_ground  mean_height - the local ground level, the mean min z of the
//                           window's "low" occupied cells (min z within kLocalGroundBand, 0.25 m,
//                           of the window's lowest min z; the window of height_above_ground).
//                           Relative, so hills above the sensor's level stay ground, and a wide
//                           flat hedge or wall top stands above the ground around it.
//   height_above_sloped_ground  mean_height - the ground of a slope through the cell: the lowest
//                           mean min z of two occupied cells opposite each other about the cell
//                           in the ground window (the cell with itself among them). On a plane
//                           every such pair means the plane's height at the centre, so a cell of
//                           a hillside or a field rising from the road is at 0 where the window
//                           minimum puts it 0.3-1 m up; a wall or a hedge stands above the pairs
//                           that cross it.
//   count_ratio             count x the cell's count scale: 1 / the returns the scan's sensor
//                           puts on level ground in that cell at that range (host/sensors
//                           scan_frame.h count_scale_table), so that a cell means the same on a
//                           VLP-16 as on an HDL-64E; NaN where the sensor is not known.
// An empty cell has every feature 0 (count 0 marks it; the MRF calls it unknown).
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace vkt::grid {

// A feature's index in a cell's values: one enumerator per row of kCellFeatureTable, in its
// order. New features go at the end (the class models store feature_index, and a model file
// whose indices moved is refused on load).
enum CellFeature : int {
  kCount,
  kMeanHeight,
  kHeightStd,
  kHeightRange,
  kHeightDisturbance,
  kMaxStep,
  kHeightAboveGround,
  kHeightAboveNeighbours,
  kRemissionMean,
  kRemissionNeighbourhood,
  kRange,
  kHeightAboveLocalGround,
  kHeightAboveSlopedGround,
  kCountRatio,
  kCellFeatureCount  // not a feature: how many there are
};

struct CellFeatureInfo {
  const char* name;
  // The points a cell needs before the feature carries information (the energy leaves the term
  // out below it: host/mrf/README.md "minimum-count rule"): a spread needs 2, a plane fit 3.
  uint32_t min_count;
  bool needs_remission;  // computed from the points' remission (intensity), not x, y, z alone
  const char* help;      // one line, for `vkterrain features cells --help`
};

inline constexpr std::array<CellFeatureInfo, kCellFeatureCount> kCellFeatureTable{{
    {"count", 1, false, "number of points in the cell"},
    {"mean_height", 1, false, "mean z (m, sensor frame)"},
    {"height_std", 2, false, "population standard deviation of z (m)"},
    {"height_range", 2, false, "max z - min z (m)"},
    {"height_disturbance", 3, false, "RMS residual of z about a ridge-regularised plane fit (m)"},
    {"max_step", 1, false, "largest |mean_height difference| to an occupied 8-neighbour (m)"},
    {"height_above_ground", 1, false,
     "max z - the lowest min z of the occupied cells in the ground window (m)"},
    {"height_above_neighbours", 1, false,
     "max z - the mean min z of the occupied 8-neighbours (m; 0 without one)"},
    {"remission_mean", 1, true, "mean remission (0..1; NaN for a scan without remission)"},
    {"remission_neighbourhood", 1, true,
     "mean remission of the points of the occupied 3 x 3 block (NaN without remission)"},
    {"range", 1, false, "horizontal distance of the cell's centre from the sensor (m)"},
    {"height_above_local_ground", 1, false,
     "mean z - the mean min z of the low cells of the ground window (m)"},
    {"height_above_sloped_ground", 1, false,
     "mean z - the lowest mean min z of two opposite cells of the ground window (m)"},
    {"count_ratio", 1, false,
     "count / the returns the sensor puts on level ground there (NaN: sensor not known)"},
}};

std::vector<std::string> cell_feature_names();    // in order, "count" first
int cell_feature_index(const std::string& name);  // -1 if unknown
// The row of a feature; nullptr if unknown.
const CellFeatureInfo* find_cell_feature(const std::string& name);

}  // namespace vkt::grid
