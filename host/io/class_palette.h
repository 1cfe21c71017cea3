// The colours of the terrain classes in every picture of a label grid (truth.png, labels.png):
// 000 Fig. 1's road grey (128,128,128), rough brown (139,90,43), obstacle red (220,0,0),
// unknown black, for class ids 0..3 (grid::Terrain). Here in io, so that the simulator and
// the classifier draw with the same palette and neither depends on the other.
#pragma once
#include <array>
#include <cstdint>
#include <span>
#include <string>

namespace vkt::io {

inline constexpr std::array<std::array<uint8_t, 3>, 4> kClassColours{
    {{128, 128, 128}, {139, 90, 43}, {220, 0, 0}, {0, 0, 0}}};

// Writes a rows x cols class grid (row-major) as an RGB PNG in kClassColours. Throws
// std::runtime_error "<path>: ..." on a size mismatch or a class id above 3.
void write_class_png(const std::string& path, std::span<const uint8_t> labels, int rows, int cols);

}  // namespace vkt::io
