// SPDX-License-Identifier: Apache-2.0
// Remission on one scale for every lidar (issue 28 item 3), applied where a scan is read,
// before any feature: the features quantise remission on KITTI's 0..1 scale and clamp above 1
// (host/grid cell_features.h), so a Velodyne driver's 0..255 intensity or an Ouster's 16-bit
// counts would saturate at 1 on every point. The scale is chosen from the field the scan has
// and the range its values span, never from a per-scan statistic such as the maximum's value
// itself (that would change the meaning of a value from scan to scan):
//   - a `reflectivity` field (Ouster's calibrated reflectivity) with a non-zero value is the
//     remission, divided by 255 where every value fits the 8-bit field of current firmware,
//     else by 65535 (the 16-bit field of the first firmware);
//   - else `intensity`: kept as is where every value is in 0..1 (KITTI's .bin, the simulator);
//     divided by 255 where the values reach above 1 but not above 255 (the 0..255 intensity of
//     the Velodyne drivers: VLP-16, HDL-32E, VLP-32C); divided by 65535 above that (16-bit
//     photon counts, an Ouster's signal or intensity channel).
// host/sensors/README.md "Remission per sensor" gives the sources and what each mapping means.
#pragma once
#include <cstddef>
#include <span>
#include <string>

#include "host/io/point_cloud.h"

namespace vkt::io {

struct RemissionScale {
  std::string source = "intensity";  // "intensity" or "reflectivity": the field taken
  std::string input = "0-1";         // the scale it was read on: "0-1", "0-255" or "0-65535"
  float divisor = 1.0f;              // remission = value / divisor (1: the points untouched)
  float input_max = 0.0f;            // the field's largest value in the scan
};

// The scale of `points`' intensity, or of `reflectivity` (one per point, or empty) where it
// has a non-zero value. Values are finite (the readers refuse or drop the others).
RemissionScale choose_remission_scale(std::span<const Point> points,
                                      std::span<const float> reflectivity = {});
// Chooses the scale and writes each point's remission on KITTI's 0..1 scale into its
// intensity (the chosen field / divisor); with divisor 1 and the intensity field, nothing is
// written (the bytes of a KITTI scan stay as read).
RemissionScale normalise_remission(PointCloud& points, std::span<const float> reflectivity = {});

}  // namespace vkt::io
