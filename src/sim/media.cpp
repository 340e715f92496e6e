#include "sim/media.h"

#include <stb/stb_image_write.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <stdexcept>

namespace lookat::sim {
namespace fs = std::filesystem;

namespace {
fs::path temporary_for(const fs::path& path) {
  return path.parent_path() / ("." + path.stem().string() + ".tmp" + std::to_string(::getpid()) +
                               path.extension().string());
}
}  // namespace

void write_png(const fs::path& path, const Image& image) {
  const fs::path temporary = temporary_for(path);
  if (!stbi_write_png(temporary.c_str(), image.width, image.height, 3, image.rgb.data(), image.width * 3)) {
    fs::remove(temporary);
    throw std::runtime_error("cannot write " + path.string());
  }
  fs::rename(temporary, path);
}

Image upscale(const Image& image, int factor) {
  Image out{image.width * factor, image.height * factor, {}};
  out.rgb.resize(static_cast<size_t>(out.width) * out.height * 3);
  for (int r = 0; r < out.height; ++r) {
    for (int c = 0; c < out.width; ++c) std::memcpy(out.pixel(r, c), image.pixel(r / factor, c / factor), 3);
  }
  return out;
}

Image side_by_side(const Image& left, const Image& right) {
  Image out{left.width + right.width, std::max(left.height, right.height), {}};
  out.rgb.assign(static_cast<size_t>(out.width) * out.height * 3, 0);
  for (int r = 0; r < left.height; ++r) std::memcpy(out.pixel(r, 0), left.pixel(r, 0), left.width * 3);
  for (int r = 0; r < right.height; ++r) std::memcpy(out.pixel(r, left.width), right.pixel(r, 0), right.width * 3);
  return out;
}

Image pad_to_even(const Image& image) {
  if (image.width % 2 == 0 && image.height % 2 == 0) return image;
  Image out{image.width + image.width % 2, image.height + image.height % 2, {}};
  out.rgb.assign(static_cast<size_t>(out.width) * out.height * 3, 0);
  for (int r = 0; r < image.height; ++r) std::memcpy(out.pixel(r, 0), image.pixel(r, 0), image.width * 3);
  return out;
}

Image video_ego(const Image& ego) { return upscale(ego, std::max(1, kVideoHeight / std::max(1, ego.height))); }

Image video_frame(const Image& ego, const Image& overview) {
  return pad_to_even(side_by_side(video_ego(ego), overview));
}

Mp4Writer::Mp4Writer(const fs::path& path, double fps, int crf)
    : path_(path), temporary_(temporary_for(path)), fps_(fps), crf_(crf) {}

namespace {
// ffmpeg's own words go to a log beside the video, and its last line into our error.
fs::path ffmpeg_log(const fs::path& temporary) { return temporary.string() + ".log"; }

std::string last_ffmpeg_line(const fs::path& log) {
  std::ifstream in(log);
  std::string line, last;
  while (std::getline(in, line)) {
    if (!line.empty()) last = line;
  }
  return last.empty() ? "" : ": " + last;
}
}  // namespace

Mp4Writer::~Mp4Writer() {
  if (pipe_) {
    ::pclose(pipe_);
    fs::remove(temporary_);
  }
  fs::remove(ffmpeg_log(temporary_));
}

void Mp4Writer::add(const Image& frame) {
  if (!pipe_) {
    if (frame.width % 2 || frame.height % 2) throw std::invalid_argument("MP4 frames need even sizes");
    width_ = frame.width;
    height_ = frame.height;
    const std::string command = "ffmpeg -loglevel error -y -f rawvideo -pix_fmt rgb24 -s " + std::to_string(width_) +
                                "x" + std::to_string(height_) + " -r " + std::to_string(fps_) +
                                " -i - -c:v libx264 -pix_fmt yuv420p -crf " + std::to_string(crf_) + " -movflags +faststart -f mp4 '" + temporary_.string() + "' 2>'" +
                                ffmpeg_log(temporary_).string() + "'";
    pipe_ = ::popen(command.c_str(), "w");
    if (!pipe_) throw std::runtime_error("cannot start ffmpeg; install it (scripts/install-deps.sh does)");
  }
  if (frame.width != width_ || frame.height != height_) throw std::invalid_argument("video frame size changed");
  if (std::fwrite(frame.rgb.data(), 1, frame.rgb.size(), pipe_) != frame.rgb.size()) {
    ::pclose(pipe_);  // the program ignores SIGPIPE (cli/main.cpp): a dead ffmpeg is an error, not a crash
    pipe_ = nullptr;
    fs::remove(temporary_);
    throw std::runtime_error("ffmpeg stopped taking frames for " + path_.string() + last_ffmpeg_line(ffmpeg_log(temporary_)));
  }
}

void Mp4Writer::finish() {
  if (!pipe_) throw std::runtime_error("no frames for " + path_.string());
  const int status = ::pclose(pipe_);
  pipe_ = nullptr;
  if (status != 0 || !fs::exists(temporary_)) {
    fs::remove(temporary_);
    throw std::runtime_error("ffmpeg failed to write " + path_.string() +
                             (WIFEXITED(status) && WEXITSTATUS(status) == 127 ? " (ffmpeg is not installed)"
                                                                              : last_ffmpeg_line(ffmpeg_log(temporary_))));
  }
  fs::remove(ffmpeg_log(temporary_));
  fs::rename(temporary_, path_);
}

void transcode_for_web(const fs::path& in, const fs::path& out, int height) {
  if (!fs::exists(in)) throw std::runtime_error(in.string() + " does not exist");
  const fs::path temporary = temporary_for(out);
  const std::string command = "ffmpeg -loglevel error -y -i '" + in.string() + "' -vf scale=-2:" + std::to_string(height) +
                              " -c:v libx264 -pix_fmt yuv420p -crf 32 -preset veryfast -an -movflags +faststart -f mp4 '" +
                              temporary.string() + "' 2>'" + ffmpeg_log(temporary).string() + "' </dev/null";
  const int status = std::system(command.c_str());
  if (status != 0 || !fs::exists(temporary)) {
    const std::string why = last_ffmpeg_line(ffmpeg_log(temporary));
    fs::remove(temporary);
    fs::remove(ffmpeg_log(temporary));
    throw std::runtime_error("ffmpeg failed to re-encode " + in.string() + " for the page" + why);
  }
  fs::remove(ffmpeg_log(temporary));
  fs::rename(temporary, out);
}

}  // namespace lookat::sim
