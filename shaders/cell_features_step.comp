#version 450
// The neighbourhood features, one invocation per cell in 16 x 16 tiles (local size 16 x 16):
//   5 max_step: the largest |mean_height difference| to an occupied 8-neighbour (0 for an
//     empty cell or one without occupied neighbours); reads features 0 and 1.
//   6 height_above_ground: the cell's max z - the lowest min z over the occupied cells of the
//     (2R+1) x (2R+1) window centred on it (R = pc.ground_r <= RMAX); 0 for an empty cell.
//     The tile's window minima are taken separably in shared memory: the tile plus an R-cell
//     halo of min z is loaded, minimised along rows, then along columns.
// Same operations as add_neighbourhood in host/grid/cell_features.cpp (exact: min and one
// subtraction).
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

const uint F = 7;
const int T = 16;     // tile side = local size
const int RMAX = 24;  // GridSpec::kMaxGroundWindowCells
const int WMAX = T + 2 * RMAX;
layout(std430, binding = 0) buffer Features { float features[]; };
layout(std430, binding = 1) readonly buffer ZExtent { vec2 zext[]; };
layout(push_constant) uniform Push {
  uint cells_per_side;
  int ground_r;
  uint pad0, pad1;
} pc;

shared float zlo[WMAX * WMAX];  // min z of the tile and its halo (+inf: empty or outside)
shared float across[WMAX * T];  // minimum over 2R+1 columns, for every row of the halo

void main() {
  int n = int(pc.cells_per_side), R = pc.ground_r, W = T + 2 * R;
  int li = int(gl_LocalInvocationIndex);
  int row0 = int(gl_WorkGroupID.y) * T - R, col0 = int(gl_WorkGroupID.x) * T - R;
  const float inf = uintBitsToFloat(0x7f800000u);
  for (int k = li; k < W * W; k += T * T) {
    int r = row0 + k / W, c = col0 + k % W;
    zlo[k] = (r >= 0 && c >= 0 && r < n && c < n) ? zext[r * n + c].x : inf;
  }
  barrier();
  for (int k = li; k < W * T; k += T * T) {
    int r = k / T, c = k % T;
    float m = inf;
    for (int d = 0; d <= 2 * R; ++d) m = min(m, zlo[r * W + c + d]);
    across[k] = m;
  }
  barrier();
  int col = int(gl_GlobalInvocationID.x), row = int(gl_GlobalInvocationID.y);
  if (col >= n || row >= n) return;
  uint base = uint(row * n + col) * F;
  float step = 0.0, above = 0.0;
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
    int lx = int(gl_LocalInvocationID.x), ly = int(gl_LocalInvocationID.y);
    float ground = inf;
    for (int d = 0; d <= 2 * R; ++d) ground = min(ground, across[(ly + d) * T + lx]);
    above = zext[row * n + col].y - ground;
  }
  features[base + 5] = step;
  features[base + 6] = above;
}
