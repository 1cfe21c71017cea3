// SPDX-License-Identifier: Apache-2.0
#version 450
// Detrend, window, real FFT and one-sided spectrum in one pass, one invocation per profile held
// in registers (fft_reg.glsl): for CPU Vulkan drivers (lavapipe), where each separate pass
// costs a loop over the SIMD lanes per value loaded or stored. Same definitions as
// spectrum_detrend_lane.comp (least-squares line or mean removed, periodic Hann window; the weights
// fold to constants) and spectrum_psd.comp (density c_k |X[k]|^2 scale, or magnitude |X[k]|).
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(constant_id = 3) const uint LOG2M = 8;  // L = 2M samples
layout(constant_id = 4) const uint WINDOW = 0;   // 0 none, 1 Hann
layout(constant_id = 5) const uint MAGNITUDE = 0;
#include "fft_reg.glsl"

layout(std430, binding = 0) readonly buffer In { vec4 x[]; };    // count x L/4
layout(std430, binding = 1) writeonly buffer Out { float P[]; }; // count x (M + 1)
layout(push_constant) uniform Push {
  uint count;
  uint first;
  float scale;  // dx / sum(w^2)
  // Detrend as two factors (none 0 0, mean 1 0, linear 1 1), not a specialization constant:
  // one pipeline serves the three modes (an unrolled L = 512 pipeline takes lavapipe seconds
  // to build; Mesa's shader cache then keeps it).
  float mean_on;
  float slope_on;
} pc;

const uint L = 2u * M;

void main() {
  uint profile = pc.first + gl_GlobalInvocationID.x;
  if (profile >= pc.count) return;
  uint base = profile * (L / 4u);
  const float centre = 0.5 * float(L - 1u);
  float s0 = 0.0, s1 = 0.0;
  [[unroll]] for (uint i = 0u; i < L / 4u; ++i) {
    vec4 v = x[base + i];
    a[2u * i] = v.xy;
    a[2u * i + 1u] = v.zw;
    s0 += (v.x + v.y) + (v.z + v.w);
    float n = float(4u * i) - centre;
    s1 += (n * v.x + (n + 1.0) * v.y) + ((n + 2.0) * v.z + (n + 3.0) * v.w);
  }
  const float fL = float(L);
  float mean = pc.mean_on * (s0 / fL);
  float slope = pc.slope_on * (s1 / (fL * (fL * fL - 1.0) / 12.0));
  [[unroll]] for (uint n = 0u; n < L; n += 2u) {
    vec2 v = a[n / 2u] - mean - slope * (vec2(float(n), float(n + 1u)) - centre);
    if (WINDOW == 1u) v *= 0.5 - 0.5 * vec2(expi(n, L).x, expi(n + 1u, L).x);
    a[n / 2u] = v;
  }
  fft_reg_forward();
  uint out_base = profile * (M + 1u);
  [[unroll]] for (uint k = 0u; k <= M; ++k) {
    vec2 X = fft_reg_output(k);
    float power = X.x * X.x + X.y * X.y;
    if (MAGNITUDE == 1u) {
      P[out_base + k] = sqrt(power);
    } else {
      float c = (k == 0u || k == M) ? 1.0 : 2.0;
      P[out_base + k] = c * pc.scale * power;
    }
  }
}
