// SPDX-License-Identifier: Apache-2.0
// Shared by every pass. The local size comes from specialization constants 0, 1, 2, set by
// vkt::Kernel from C++ (runtime/kernel.h).
#ifndef VKT_COMMON_GLSL
#define VKT_COMMON_GLSL
layout(local_size_x_id = 0, local_size_y_id = 1, local_size_z_id = 2) in;
#endif
