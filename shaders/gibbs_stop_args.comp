// SPDX-License-Identifier: Apache-2.0
#version 450
// The early stop of the Gibbs schedule (host/mrf/gibbs.cpp) without running the stopped sweeps:
// before sweep s >= 1, one invocation reads counts[s - 1] (the cells sweep s - 1 changed) and
// writes the workgroup counts of sweep s's dispatches, which run as indirect dispatches: the full
// counts, or 0 (nothing runs) once the previous sweep changed fewer cells than the threshold.
// A stopped sweep adds no changes, so its counts[s] stays 0 and every later sweep stops too.
// (Each sweep's dispatches also check counts[s - 1] themselves; on llvmpipe that check saves no
// time, since a shader's body runs for every invocation, returned or not.)
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(std430, binding = 0) readonly buffer Counts { uint counts[]; };
layout(std430, binding = 1) writeonly buffer Args { uint args[]; };  // x, y, z per dispatch, 4 per sweep
layout(push_constant) uniform Push {
  uint sweep, stop_threshold, dispatches, pad;
  uvec4 groups_x, groups_y;  // of each of the sweep's dispatches (at most 4)
} pc;

void main() {
  if (gl_GlobalInvocationID.x != 0u) return;
  bool stopped = counts[pc.sweep - 1u] < pc.stop_threshold;
  for (uint d = 0u; d < pc.dispatches; ++d) {
    uint base = (pc.sweep * 4u + d) * 3u;
    args[base] = stopped ? 0u : pc.groups_x[d];
    args[base + 1u] = pc.groups_y[d];
    args[base + 2u] = 1u;
  }
}
