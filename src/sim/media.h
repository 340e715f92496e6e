// Writing images and videos a person can look at: PNG (stb_image_write) and
// MP4 (H.264 through Debian's ffmpeg). Both write under a temporary name and
// rename when complete.
#pragma once

#include <cstdio>
#include <filesystem>
#include <string>

#include "sim/image.h"

namespace lookat::sim {

void write_png(const std::filesystem::path& path, const Image& image);

/// Nearest-neighbour upscaling by an integer factor (for tiny ego images).
Image upscale(const Image& image, int factor);
/// Images side by side, top-aligned, on black.
Image side_by_side(const Image& left, const Image& right);
/// Adds a black column and row where needed so both sizes are even (H.264 needs it).
Image pad_to_even(const Image& image);

class Mp4Writer {
 public:
  /// \brief Starts ffmpeg; frames must all be width x height (even sizes).
  Mp4Writer(const std::filesystem::path& path, int width, int height, double fps);
  ~Mp4Writer();
  void add(const Image& frame);
  /// \brief Waits for ffmpeg and renames the file into place; throws if ffmpeg failed.
  void finish();

 private:
  std::filesystem::path path_, temporary_;
  int width_, height_;
  std::FILE* pipe_ = nullptr;
};

}  // namespace lookat::sim
