// SPDX-License-Identifier: Apache-2.0
// Grey-level co-occurrence matrices (GLCM): seed 001 Sec. 2.2, seed 002 Sec. 2.2.2, after
// Haralick, Shanmugam and Dinstein (1973). CPU reference and Vulkan pass side by side.
//
// Conventions (host/texture/README.md has the full list):
//  - Quantisation to L levels (2..256): uint8 v -> floor(v L / 256); float v in [0, 1] ->
//    min(floor(v L), L - 1). NaN or a float outside [0, 1] is an error, never clamped silently.
//  - An offset (dx, dy) pairs the reference pixel (row r, column c) with its neighbour at
//    (r + dy, c + dx); the pair (level i, level j) counts in P[i][j]. Pairs whose neighbour
//    falls outside the image (or tile) are not counted: no wrap-around, no padding.
//  - Distance d and angle a (degrees) give scikit-image's offset (graycomatrix / _glcm_loop):
//    dy = round(sin(a) d), dx = round(cos(a) d), so 0 -> (d, 0), 45 -> (d, d),
//    90 -> (0, d) (the row below), 135 -> (-d, d). MATLAB's graycomatrix points 45 and 135
//    upwards instead; with --symmetric only 45/135 differ between the two.
//  - Symmetric: P + P^T (each pair counted in both orders), as skimage's symmetric=True.
//  - Normalised: each matrix is divided by its number of counted pairs (x2 if symmetric).
//  - Average: the mean of the normalised matrices of all offsets (one matrix per image), not
//    the mean of per-offset features.
//  - Matrix order: image-major, then offset in the order given (distance-major, then angle,
//    like skimage's P[:, :, d, a] read in C order).
#pragma once
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "runtime/vkt.h"

namespace vkt::texture {

constexpr int kMinLevels = 2, kMaxLevels = 256;

struct Offset {
  int dx = 1, dy = 0;
  bool operator==(const Offset&) const = default;
};

// skimage's offsets for every (distance, angle in degrees), distance-major. Throws on a
// distance < 1 or a non-finite angle.
std::vector<Offset> offsets_from(std::span<const int> distances,
                                 std::span<const double> angles_deg);

// A batch of equally sized images of grey levels in [0, levels), row-major, image-major.
struct LevelBatch {
  size_t count = 0;
  int height = 0, width = 0;
  int levels = 0;
  std::vector<uint8_t> pixels;  // count * height * width
};

LevelBatch quantize_u8(std::span<const uint8_t> values, size_t count, int height, int width,
                       int levels);
// `what` names the input in error messages ("in.npy").
LevelBatch quantize_float(std::span<const float> values, size_t count, int height, int width,
                          int levels, const std::string& what = "input");
LevelBatch quantize_double(std::span<const double> values, size_t count, int height, int width,
                           int levels, const std::string& what = "input");

// The non-overlapping tile_h x tile_w tiles of every image, row by row; a partial tile at the
// right or bottom edge is left out. Throws if no tile fits.
LevelBatch tiles_of(const LevelBatch& images, int tile_h, int tile_w);

struct GlcmOptions {
  std::vector<Offset> offsets{{1, 0}};
  bool symmetric = false;
  bool average = false;
};

// Number of pixel pairs an offset yields in an h x w image (before symmetrisation).
size_t pair_count(Offset o, int height, int width);
// Throws std::invalid_argument naming the fault (levels out of range, no offset, an offset that
// yields no pair in this image size, pixel values >= levels, wrong pixel count).
void validate(const LevelBatch& batch, const GlcmOptions& options);

size_t matrix_count(const LevelBatch& batch, const GlcmOptions& options);

// CPU reference: normalised matrices [matrix][i][j] in double.
std::vector<double> glcm_cpu(const LevelBatch& batch, const GlcmOptions& options);

}  // namespace vkt::texture
