// An RGB image, rows top to bottom, 3 bytes per pixel. Plain data, no GL.
#pragma once

#include <cstdint>
#include <vector>

namespace lookat::sim {

struct Image {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;  ///< width * height * 3

  std::uint8_t* pixel(int row, int col) { return rgb.data() + 3 * (static_cast<size_t>(row) * width + col); }
  const std::uint8_t* pixel(int row, int col) const {
    return rgb.data() + 3 * (static_cast<size_t>(row) * width + col);
  }
};

}  // namespace lookat::sim
