#version 450
// cell_features_bin_scan for the int32-pair path (MomentPath::Int32Pairs): the same scan, and it
// lists the occupied cells (list, in cell order; work: the counts of the indirect dispatches of
// cell_features_i32 and cell_features_step_i32).
#define VKT_SCAN_LIST
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "cell_features_bin_scan.glsl"
