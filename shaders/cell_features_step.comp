#version 450
// Cell feature 5, max_step: the largest |mean_height difference| to an occupied 8-neighbour
// (0 for an empty cell or one without occupied neighbours). Reads features 0 and 1, writes 5.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

const uint F = 6;
layout(std430, binding = 0) buffer Features { float features[]; };
layout(push_constant) uniform Push {
  uint cells_per_side;
  float half_extent;
  float cell_m;
  float ridge;
} pc;

void main() {
  int n = int(pc.cells_per_side);
  int col = int(gl_GlobalInvocationID.x), row = int(gl_GlobalInvocationID.y);
  if (col >= n || row >= n) return;
  uint base = uint(row * n + col) * F;
  float step = 0.0;
  if (features[base] != 0.0) {
    float h = features[base + 1];
    for (int dr = -1; dr <= 1; ++dr) {
      for (int dc = -1; dc <= 1; ++dc) {
        int rr = row + dr, cc = col + dc;
        if ((dr == 0 && dc == 0) || rr < 0 || cc < 0 || rr >= n || cc >= n) continue;
        uint nb = uint(rr * n + cc) * F;
        if (features[nb] == 0.0) continue;
        step = max(step, abs(features[nb + 1] - h));
      }
    }
  }
  features[base + 5] = step;
}
