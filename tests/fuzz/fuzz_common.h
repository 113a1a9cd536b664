// Shared plumbing for the libFuzzer targets: the readers under test take paths, so each input
// is written into a scratch folder private to this process. A reader may refuse an input only
// with relume::Error (the clear, file-naming message the stages print); any other exception
// escapes and libFuzzer reports it, like a crash, as a finding.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

#include <spdlog/spdlog.h>

#include "relume/error.h"

namespace relume::fuzz {

namespace fs = std::filesystem;

// A folder under $TMPDIR (or /tmp) unique to this process, created on first use.
inline const fs::path& ScratchDir() {
  static const fs::path dir = [] {
    const char* tmp = std::getenv("TMPDIR");
    fs::path d = fs::path(tmp != nullptr && *tmp != '\0' ? tmp : "/tmp") /
                 ("relume-fuzz-" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d;
  }();
  return dir;
}

inline void WriteBytes(const fs::path& path, std::string_view bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), std::streamsize(bytes.size()));
}

// Inputs that stand for several files hold them one after another, separated by this line
// (the seeds in corpus/ are made that way; see corpus/README.md).
constexpr std::string_view kFileSeparator = "\n--relume-next-file--\n";

// The first `n` parts of `input` (missing parts are empty, the last takes the rest).
inline std::vector<std::string_view> SplitFiles(std::string_view input, size_t n) {
  std::vector<std::string_view> parts;
  while (parts.size() + 1 < n) {
    const size_t at = input.find(kFileSeparator);
    if (at == std::string_view::npos) break;
    parts.push_back(input.substr(0, at));
    input.remove_prefix(at + kFileSeparator.size());
  }
  parts.push_back(input);
  parts.resize(n);
  return parts;
}

inline std::string_view AsView(const uint8_t* data, size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

// Runs `read`, accepting a clean refusal (relume::Error) and nothing else.
template <typename F>
int Accepting(F&& read) {
  try {
    read();
  } catch (const relume::Error&) {
  }
  return 0;
}

// Quiet logging: the readers' warnings would flood the fuzzer's output.
inline void Quiet() { spdlog::set_level(spdlog::level::off); }

// A COLMAP model folder in the scratch folder from the input: cameras, images and points3D
// (each with `extension`, ".bin" or ".txt") joined by kFileSeparator.
inline fs::path WriteColmapModel(const uint8_t* data, size_t size, const std::string& extension) {
  const fs::path dir = ScratchDir() / "model";
  fs::create_directories(dir);
  const auto parts = SplitFiles(AsView(data, size), 3);
  WriteBytes(dir / ("cameras" + extension), parts[0]);
  WriteBytes(dir / ("images" + extension), parts[1]);
  WriteBytes(dir / ("points3D" + extension), parts[2]);
  return dir;
}

}  // namespace relume::fuzz
