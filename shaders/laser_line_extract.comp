// SPDX-License-Identifier: Apache-2.0
#version 450
// Laser-line extraction (seed 002 Sec. 2.2.1): one invocation per image column (x) and image (y).
// Peak finder: the brightest row of the column (the middle of its first run of equal maxima);
// a column whose peak rises less than min_contrast above the column mean has no line. Around the
// peak (+- half_window rows), the centre of mass of the intensity above the threshold
// t = (peak + mean) / 2 gives the sub-pixel row: only the upper half of the peak counts, so the
// halo and the background do not pull the estimate. All sums are integers (exact on CPU and GPU);
// the row is triangulated into laser-plane (x, y) through the homography H.
// Output per column: (row, x, y, strength = peak - mean); no line: (-1, 0, 0, 0).
// Mirrors vkt::striper::extract_line_cpu (host/striper/laser_line.cpp) operation for operation.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(std430, binding = 0) readonly buffer Pixels { uint words[]; };  // u8 pixels, 4 per word
layout(std430, binding = 1) writeonly buffer Line { vec4 points[]; };  // images * width
layout(push_constant) uniform Push {
  uint width;
  uint height;
  uint images;
  uint half_window;
  uint min_contrast;
  uint pad0, pad1, pad2;
  vec4 h0;  // H row-major: h0 = (H00, H01, H02, H10)
  vec4 h1;  //              h1 = (H11, H12, H20, H21)
  vec4 h2;  //              h2 = (H22, -, -, -)
} pc;

uint pixel(uint index) { return (words[index >> 2] >> ((index & 3u) * 8u)) & 0xffu; }

void main() {
  uint col = gl_GlobalInvocationID.x, img = gl_GlobalInvocationID.y;
  if (col >= pc.width || img >= pc.images) return;
  uint base = img * pc.height * pc.width + col;

  uint peak = 0u, first = 0u, last = 0u, sum = 0u;
  for (uint r = 0u; r < pc.height; ++r) {
    uint p = pixel(base + r * pc.width);
    sum += p;
    if (p > peak) {
      peak = p;
      first = r;
      last = r;
    } else if (p == peak && last + 1u == r) {
      last = r;
    }
  }
  uint mean = sum / pc.height;
  uint out_index = img * pc.width + col;
  if (peak < mean + pc.min_contrast) {
    points[out_index] = vec4(-1.0, 0.0, 0.0, 0.0);
    return;
  }
  uint centre = (first + last) / 2u;
  uint t = (peak + mean) / 2u;
  uint r0 = centre >= pc.half_window ? centre - pc.half_window : 0u;
  uint r1 = min(centre + pc.half_window, pc.height - 1u);
  int weight = 0, moment = 0;
  for (uint r = r0; r <= r1; ++r) {
    uint p = pixel(base + r * pc.width);
    if (p > t) {
      int w = int(p - t);
      weight += w;
      moment += (int(r) - int(centre)) * w;
    }
  }
  if (weight == 0) {
    points[out_index] = vec4(-1.0, 0.0, 0.0, 0.0);
    return;
  }
  precise float row = float(centre) + float(moment) / float(weight);
  precise float u = float(col);
  precise float X = pc.h0.x * u + pc.h0.y * row + pc.h0.z;
  precise float Y = pc.h0.w * u + pc.h1.x * row + pc.h1.y;
  precise float W = pc.h1.z * u + pc.h1.w * row + pc.h2.x;
  points[out_index] = vec4(row, X / W, Y / W, float(peak - mean));
}
