#version 450
// cell_features_i32 with features_from_moments as a soft-double step program (one loop, a few
// call sites): for CPU devices, where the straight-line form takes lavapipe many seconds to build.
// Over the occupied cells that cell_features_i32_moments listed (1-D indirect dispatch).
#define VKT_SOFT_PROGRAM
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#include "common.glsl"
#include "soft_f64.glsl"

#include "cell_features_i32.glsl"
