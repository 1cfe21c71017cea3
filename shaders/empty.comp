// SPDX-License-Identifier: Apache-2.0
#version 450
// Does nothing: the dispatch-overhead benchmark (perf/bench_runtime.cpp) times it.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(std430, binding = 0) buffer Data { uint data[]; };

void main() {}
