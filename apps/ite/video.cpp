#include "apps/ite/video.hpp"

#include <csignal>
#include <fmt/core.h>
#include <stdexcept>
#include <sys/wait.h>
#include <unistd.h>

#include "ite/core/error.hpp"

namespace ite::app {

namespace {

/// Quotes a path for the shell.
std::string quoted(const std::string& s) {
  std::string q = "'";
  for (char c : s) {
    q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  }
  return q + "'";
}

}  // namespace

VideoWriter::VideoWriter(std::filesystem::path out, int width, int height, double fps)
    : out_(std::move(out)), width_(width), height_(height) {
  const std::string ext = out_.extension().string();
  std::string encode;
  if (ext == ".mp4") {
    encode = "-c:v libx264 -preset medium -crf 23 -pix_fmt yuv420p -movflags +faststart";
  } else if (ext == ".gif") {
    encode = "-vf \"fps=15,split[a][b];[a]palettegen=max_colors=128[p];[b][p]paletteuse\" "
             "-loop 0";
  } else {
    throw ConfigError(fmt::format("--out {}: expected a video file ending in .mp4 or .gif",
                                  out_.string()));
  }
  if (!(fps > 0.0 && fps <= 240.0)) {
    throw ConfigError(fmt::format("--fps {}: expected 1..240 frames per second", fps));
  }
  const std::filesystem::path dir =
      out_.has_parent_path() ? out_.parent_path() : std::filesystem::path(".");
  if (!std::filesystem::is_directory(dir)) {
    throw IoError(fmt::format("{}: the folder {} does not exist", out_.string(), dir.string()));
  }
  tmp_ = dir / fmt::format(".{}.tmp{}{}", out_.stem().string(), getpid(), ext);
  // a dead ffmpeg must give an error, not kill us with SIGPIPE
  std::signal(SIGPIPE, SIG_IGN);
  const std::string cmd = fmt::format(
      "ffmpeg -hide_banner -loglevel error -nostdin -y -f rawvideo -pix_fmt rgb24 -s {}x{} "
      "-r {} -i - {} {}",
      width_, height_, fps, encode, quoted(tmp_.string()));
  pipe_ = popen(cmd.c_str(), "w");
  if (pipe_ == nullptr) {
    throw IoError(fmt::format("{}: cannot start ffmpeg (install it: scripts/install_deps.sh)",
                              out_.string()));
  }
}

VideoWriter::~VideoWriter() {
  if (pipe_ != nullptr) {
    pclose(pipe_);
    std::error_code ec;
    std::filesystem::remove(tmp_, ec);
  }
}

void VideoWriter::add(const sim::render::Image& frame) {
  if (frame.width != width_ || frame.height != height_ ||
      frame.rgb.size() != static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_) * 3U) {
    throw std::invalid_argument(fmt::format("VideoWriter::add: a {}x{} frame for a {}x{} video",
                                            frame.width, frame.height, width_, height_));
  }
  if (pipe_ == nullptr ||
      std::fwrite(frame.rgb.data(), 1, frame.rgb.size(), pipe_) != frame.rgb.size()) {
    throw IoError(fmt::format("{}: ffmpeg stopped taking frames (its message is above; is "
                              "ffmpeg installed? scripts/install_deps.sh)",
                              out_.string()));
  }
  ++num_frames_;
}

void VideoWriter::finish() {
  if (pipe_ == nullptr) {
    throw IoError(fmt::format("{}: the video is already finished", out_.string()));
  }
  const int status = pclose(pipe_);
  pipe_ = nullptr;
  if (status == -1 || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::error_code ec;
    std::filesystem::remove(tmp_, ec);
    const int code = status != -1 && WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    throw IoError(fmt::format("{}: ffmpeg failed (exit code {}{})", out_.string(), code,
                              code == 127 ? ": ffmpeg not found; scripts/install_deps.sh installs "
                                            "it"
                                          : "; its message is above"));
  }
  std::filesystem::rename(tmp_, out_);
}

}  // namespace ite::app
