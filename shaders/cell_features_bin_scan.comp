#version 450
// Binning, step 2 of 3: exclusive prefix sum of the per-cell counts, each rounded up to a
// multiple of 4 so that every cell's points start on a 32-byte boundary (cell_features reads
// 4 packed points per load) -> offs[cell] = (first slot, count). One workgroup: each
// invocation scans a contiguous chunk of groups of 4 cells (uvec4 loads and stores), the chunk
// totals are scanned in shared memory. The counts are reset to zero once read, so the next
// scan needs no clearing command. The counts buffer is padded to a multiple of 4 cells.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "cell_features_bin_scan.glsl"
