// An RGB image, rows top to bottom, 3 bytes per pixel. Plain data, no GL.
#pragma once

#include <cstdint>
#include <cstring>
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

  /// \brief The image of RGB rows read from OpenGL, whose rows run bottom to top.
  static Image from_gl_rows(const std::uint8_t* bottom_up, int width, int height) {
    Image image{width, height, std::vector<std::uint8_t>(static_cast<size_t>(width) * height * 3)};
    const size_t row = static_cast<size_t>(width) * 3;
    for (int r = 0; r < height; ++r) std::memcpy(image.rgb.data() + r * row, bottom_up + (height - 1 - r) * row, row);
    return image;
  }
};

}  // namespace lookat::sim
