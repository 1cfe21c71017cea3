// SPDX-License-Identifier: Apache-2.0
#version 450
// The IRI of one profile per invocation (host/spectral/iri.h): slopes over the moving-average
// base, the golden car's exact discretisation x' = ST x + PR s, the rectified suspension stroke
// |zs - zu| summed over the whole profile and per segment, in m/km.
// Each profile's recursion is serial; a batch gives one lane per profile.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(std430, binding = 0) readonly buffer Profiles { float y[]; };  // rows x length
layout(std430, binding = 1) writeonly buffer Out { float iri[]; };   // rows x (1 + segments)
layout(push_constant) uniform Push {
  float st[16];
  float pr[4];
  float inv_base_m;
  float inv_lead_in_m;
  uint rows;
  uint samples;
  uint base;
  uint lead_in;
  uint segment_steps;
  uint segments;
} pc;

void main() {
  uint row = gl_GlobalInvocationID.x;
  if (row >= pc.rows) return;
  uint o = row * pc.samples;
  uint outputs = 1u + pc.segments;
  float s0 = (y[o + pc.lead_in] - y[o]) * pc.inv_lead_in_m;
  vec4 z = vec4(s0, 0.0, s0, 0.0);
  mat4 st = mat4(pc.st[0], pc.st[4], pc.st[8], pc.st[12],  // columns of the row-major ST
                 pc.st[1], pc.st[5], pc.st[9], pc.st[13],
                 pc.st[2], pc.st[6], pc.st[10], pc.st[14],
                 pc.st[3], pc.st[7], pc.st[11], pc.st[15]);
  vec4 pr = vec4(pc.pr[0], pc.pr[1], pc.pr[2], pc.pr[3]);
  uint steps = pc.samples - pc.base;
  float total = 0.0, segment = 0.0;
  uint seg = 0u, in_seg = 0u;
  for (uint i = 0u; i < steps; ++i) {
    float s = (y[o + i + pc.base] - y[o + i]) * pc.inv_base_m;
    z = st * z + pr * s;
    float rect = abs(z.x - z.z);
    total += rect;
    segment += rect;
    if (++in_seg == pc.segment_steps) {
      if (seg < pc.segments) iri[row * outputs + 1u + seg] = 1000.0 * segment / float(pc.segment_steps);
      ++seg;
      in_seg = 0u;
      segment = 0.0;
    }
  }
  iri[row * outputs] = 1000.0 * total / float(steps);
}
