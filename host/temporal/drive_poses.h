// SPDX-License-Identifier: Apache-2.0
// The pose of every scan of a run (host/io/sequence.h has the formats and their frames):
// scans of a sequence folder (SEQ/velodyne/NNNNNN.bin) take line NNNNNN of SEQ's poses, turned
// into sensor-to-world poses through SEQ/calib.txt's Tr:; with a pose file every scan takes the
// line of its place in the run. `drive` numbers the drives: scans of different sequence
// folders are different drives, and the fusion starts afresh at each.
#pragma once
#include <string>
#include <vector>

#include "host/io/scan_list.h"
#include "host/io/sequence.h"

namespace vkt::temporal {

struct DrivePoses {
  std::vector<io::Pose> pose;  // one a scan
  std::vector<int> drive;      // one a scan
};

// Throws std::runtime_error naming the file: "<file>: 9 poses for 10 scans", "<scan>: no poses
// for it (a sequence folder's poses.txt and calib.txt, or --poses FILE)", "<poses.txt>: no line
// for frame 12 (it has 10)", and the readers' faults.
DrivePoses drive_poses(const std::vector<io::ScanJob>& jobs, const std::string& pose_file = "");

}  // namespace vkt::temporal
