// MP4 (H.264) through the `ffmpeg` program: frames are streamed to it as they are rendered,
// so a long turntable never sits in memory; the file appears only once it is complete.
#pragma once

#include <cstdio>
#include <filesystem>
#include <string>

#include "relume/image.h"

namespace relume {

class VideoWriter {
 public:
  // Starts ffmpeg (found through PATH) writing to a temporary sibling of `path`. Frames are
  // `width` x `height` display-linear RGB (ToDisplay's output).
  VideoWriter(const std::filesystem::path& path, int width, int height, double fps,
              const std::string& ffmpeg = "ffmpeg");
  ~VideoWriter();  // without Finish(): stops ffmpeg and removes the partial file
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  void AddFrame(const Image& display);
  // Waits for ffmpeg and renames the video into place; errors carry ffmpeg's own message.
  void Finish();
  int Frames() const { return frames_; }

 private:
  void Abort();

  std::filesystem::path path_, temp_, log_;
  int width_, height_, frames_ = 0;
  FILE* pipe_ = nullptr;
};

// Whether `ffmpeg` can be run (for a clear error before hours of rendering).
void CheckVideoEncoder(const std::string& ffmpeg = "ffmpeg");

}  // namespace relume
