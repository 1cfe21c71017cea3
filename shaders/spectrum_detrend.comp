// SPDX-License-Identifier: Apache-2.0
#version 450
// Detrend and window each profile (host/spectral/spectrum.h): one workgroup per profile.
// mode 2: the least-squares line is removed. With centred abscissae t = n - (L-1)/2 the line's
// mean and slope decouple: a = sum(x) / L, b = sum(t x) / sum(t^2), sum(t^2) = L (L^2 - 1) / 12.
// mode 1: the mean is removed; mode 0: nothing. window 1: periodic Hann from the twiddle table
// (cos(2 pi n / L) = tw[n].x, computed on the host in double).
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(std430, binding = 0) readonly buffer In { float x[]; };
layout(std430, binding = 1) writeonly buffer Out { float y[]; };
layout(std430, binding = 2) readonly buffer Twiddle { vec2 tw[]; };
layout(push_constant) uniform Push {
  uint len;
  uint count;
  uint first;  // first profile of this dispatch
  uint mode;
  uint window;
} pc;

const uint kMaxThreads = 256;  // the host uses at most 256 invocations per group
shared vec2 partial[kMaxThreads];

void main() {
  uint profile = pc.first + gl_WorkGroupID.x;
  uint tid = gl_LocalInvocationID.x;
  uint threads = gl_WorkGroupSize.x;
  if (profile >= pc.count) return;  // uniform per group: barriers stay in uniform control flow
  uint base = profile * pc.len;
  float centre = 0.5 * float(pc.len - 1);

  vec2 s = vec2(0.0);
  for (uint n = tid; n < pc.len; n += threads) {
    float v = x[base + n];
    s += vec2(v, (float(n) - centre) * v);
  }
  partial[tid] = s;
  barrier();
  for (uint half_ = threads / 2; half_ > 0; half_ /= 2) {
    if (tid < half_) partial[tid] += partial[tid + half_];
    barrier();
  }
  float L = float(pc.len);
  float mean = pc.mode >= 1 ? partial[0].x / L : 0.0;
  float slope = pc.mode == 2 ? partial[0].y / (L * (L * L - 1.0) / 12.0) : 0.0;
  for (uint n = tid; n < pc.len; n += threads) {
    float v = x[base + n] - mean - slope * (float(n) - centre);
    if (pc.window == 1) v *= 0.5 - 0.5 * tw[n].x;
    y[base + n] = v;
  }
}
