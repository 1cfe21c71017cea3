#version 450
// The int32-pair path's cell features 1, 2, 4 (mean_height, height_std, height_disturbance) and
// the mean of ext, for the occupied cells that cell_features_i32_moments listed (1-D indirect
// dispatch over the list): the same double operations as features_from_moments in
// host/grid/cell_features.cpp done in soft_f64.glsl's correctly rounded binary64 on the exact
// sums, so that every feature has the CPU's bits (GPUs and CPU devices alike).
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "soft_f64.glsl"

#include "cell_features_i32.glsl"
