// SPDX-License-Identifier: Apache-2.0
// The colours and names of the terrain classes in every picture of a label grid (truth.png,
// labels.png, the demo's compare.png): 000 Fig. 1's road grey (128,128,128), rough brown
// (139,90,43), obstacle red (220,0,0), unknown black, for class ids 0..3 (grid::Terrain).
// Here in io, so that the simulator and the classifier draw with the same palette and neither
// depends on the other. The pictures themselves: host/io/class_picture.h.
#pragma once
#include <array>
#include <cstdint>
#include <string_view>

namespace vkt::io {

inline constexpr std::array<std::array<uint8_t, 3>, 4> kClassColours{
    {{128, 128, 128}, {139, 90, 43}, {220, 0, 0}, {0, 0, 0}}};
inline constexpr std::array<std::string_view, 4> kClassNames{"road", "rough", "obstacle",
                                                             "unknown"};

}  // namespace vkt::io
