#include "relume/video.h"

#include <csignal>
#include <cstdlib>
#include <vector>

#include "relume/error.h"
#include "relume/files.h"

namespace relume {

namespace {

std::string ShellQuote(const std::string& s) {
  std::string quoted = "'";
  for (char c : s) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

}  // namespace

void CheckVideoEncoder(const std::string& ffmpeg) {
  if (FindProgram(ffmpeg).empty()) {
    Fail(
        "cannot find the '{}' program in PATH: MP4 output needs it (apt install ffmpeg), or "
        "leave out --video and use the PNG frames",
        ffmpeg);
  }
}

VideoWriter::VideoWriter(const fs::path& path, int width, int height, double fps,
                         const std::string& ffmpeg)
    : path_(path), width_(width), height_(height) {
  CheckVideoEncoder(ffmpeg);
  if (width < 1 || height < 1) Fail("video {}: empty frame size", path.string());
  if (!(fps > 0 && fps <= 1000)) Fail("video {}: frame rate must be in (0, 1000]", path.string());
  temp_ = TemporarySibling(path);  // keeps the .mp4 ffmpeg chooses the format by
  log_ = TemporarySibling(path);
  log_ += ".log";
  // H.264 in yuv420p (what every player plays) needs even sides: pad by one pixel if odd.
  const std::string command = fmt::format(
      "{} -hide_banner -loglevel error -y -f rawvideo -pix_fmt rgb24 -s {}x{} -r {} -i - "
      "-vf 'pad=ceil(iw/2)*2:ceil(ih/2)*2' -c:v libx264 -pix_fmt yuv420p -crf 18 "
      "-movflags +faststart {} 2> {}",
      ShellQuote(FindProgram(ffmpeg).string()), width, height, fps, ShellQuote(temp_.string()),
      ShellQuote(log_.string()));
  // A dying ffmpeg must surface as a write error, not as SIGPIPE killing the render.
  std::signal(SIGPIPE, SIG_IGN);
  pipe_ = ::popen(command.c_str(), "w");
  if (pipe_ == nullptr) Fail("video {}: cannot start ffmpeg", path.string());
}

VideoWriter::~VideoWriter() { Abort(); }

void VideoWriter::Abort() {
  if (pipe_ != nullptr) {
    ::pclose(pipe_);
    pipe_ = nullptr;
  }
  std::error_code ec;
  fs::remove(temp_, ec);
  fs::remove(log_, ec);
}

void VideoWriter::AddFrame(const Image& display) {
  if (pipe_ == nullptr) Fail("video {}: already finished", path_.string());
  if (display.width != width_ || display.height != height_ || display.channels < 3) {
    Fail("video {}: frame {} is {}x{}, the video {}x{} (every view needs the same size)",
         path_.string(), frames_, display.width, display.height, width_, height_);
  }
  std::vector<uint8_t> bytes(size_t(width_) * height_ * 3);
  for (int y = 0; y < height_; ++y) {
    for (int x = 0; x < width_; ++x) {
      const size_t p = size_t(y) * width_ + x;
      for (int c = 0; c < 3; ++c) bytes[p * 3 + c] = EncodeSrgb8(display.At(x, y, c));
    }
  }
  if (std::fwrite(bytes.data(), 1, bytes.size(), pipe_) != bytes.size()) {
    const std::string tail = ReadFileTail(log_, 2000);
    Abort();
    Fail("video {}: ffmpeg stopped taking frames: {}", path_.string(), tail);
  }
  ++frames_;
}

void VideoWriter::Finish() {
  if (pipe_ == nullptr) Fail("video {}: already finished", path_.string());
  const int status = ::pclose(pipe_);
  pipe_ = nullptr;
  if (status != 0 || frames_ == 0) {
    const std::string tail = ReadFileTail(log_, 2000);
    Abort();
    Fail("video {}: ffmpeg failed (status {}, {} frames): {}", path_.string(), status, frames_,
         tail);
  }
  fs::rename(temp_, path_);
  std::error_code ec;
  fs::remove(log_, ec);
}

}  // namespace relume
