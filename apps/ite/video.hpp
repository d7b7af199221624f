#pragma once

#include <cstdio>
#include <filesystem>
#include <string>

#include "ite/sim/render/scene_renderer.hpp"

namespace ite::app {

/// Encodes RGB frames into a video with Debian's ffmpeg (a child process fed through a pipe):
/// .mp4 (H.264, yuv420p, plays everywhere) or .gif (palette-optimised). The file appears
/// atomically when finish() succeeds; until then ffmpeg writes a temporary file beside it.
class VideoWriter {
 public:
  /// @throws ite::ConfigError for an unknown extension; ite::IoError if ffmpeg cannot start
  VideoWriter(std::filesystem::path out, int width, int height, double fps);
  ~VideoWriter();
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;
  VideoWriter(VideoWriter&&) = delete;
  VideoWriter& operator=(VideoWriter&&) = delete;

  /// @throws std::invalid_argument for a frame of another size; ite::IoError if ffmpeg stopped
  void add(const sim::render::Image& frame);

  /// Closes the stream, waits for ffmpeg and moves the file into place.
  /// @throws ite::IoError naming the file when ffmpeg fails (its message went to stderr)
  void finish();

  [[nodiscard]] int num_frames() const { return num_frames_; }

 private:
  std::filesystem::path out_;
  std::filesystem::path tmp_;
  int width_{0};
  int height_{0};
  int num_frames_{0};
  FILE* pipe_{nullptr};
};

}  // namespace ite::app
