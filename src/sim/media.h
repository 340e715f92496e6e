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

// Videos for a person: the ego image upscaled to about kVideoHeight rows,
// beside the overview camera rendered at kOverviewWidth x kVideoHeight.
inline constexpr int kVideoHeight = 384;
inline constexpr int kOverviewWidth = 512;
/// The ego image upscaled (nearest neighbour) to about kVideoHeight rows.
Image video_ego(const Image& ego);
/// Ego (upscaled) and overview side by side, padded to even sizes.
Image video_frame(const Image& ego, const Image& overview);

class Mp4Writer {
 public:
  /// \brief ffmpeg starts with the first frame, whose size (even) all frames
  /// must have. crf: x264's quality (lower is better; 30 for a web page's).
  Mp4Writer(const std::filesystem::path& path, double fps, int crf = 20);
  ~Mp4Writer();
  void add(const Image& frame);
  /// \brief Waits for ffmpeg and renames the file into place; throws if ffmpeg failed.
  void finish();

 private:
  std::filesystem::path path_, temporary_;
  double fps_;
  int crf_;
  int width_ = 0, height_ = 0;
  std::FILE* pipe_ = nullptr;
};

/// \brief Re-encodes an MP4 for a web page: H.264 (yuv420p, which every
/// browser plays), `height` rows, a low bit rate (CRF 32), the index first
/// (faststart) so that it plays before it has loaded. Written atomically;
/// throws naming ffmpeg's last line if it fails.
void transcode_for_web(const std::filesystem::path& in, const std::filesystem::path& out, int height = 240);

}  // namespace lookat::sim
