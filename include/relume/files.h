// File-system helpers: reading with clear errors, atomic writes (temporary name, then rename),
// and SHA-256 checksums for records and bundles.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace relume {

namespace fs = std::filesystem;

std::string ReadTextFile(const fs::path& path);
// The last `max_bytes` of a text file (prefixed "..." when cut), or "" when it cannot be read:
// for quoting a program's log in an error message.
std::string ReadFileTail(const fs::path& path, size_t max_bytes);
std::vector<uint8_t> ReadBinaryFile(const fs::path& path);

// Writes to "<path>.tmp-<pid>", flushes and renames over `path`, so a reader never sees a
// half-written file and an earlier result survives a failed write.
void WriteFileAtomic(const fs::path& path, const void* data, size_t size);
void WriteTextFileAtomic(const fs::path& path, const std::string& text);
// A temporary sibling name for `path`, unique to this process, for writers that need a path.
fs::path TemporarySibling(const fs::path& path);

std::string Sha256Hex(const void* data, size_t size);
std::string Sha256Hex(const std::string& text);
std::string Sha256File(const fs::path& path);
// Hash of a directory tree: relative names and contents, in sorted order.
std::string Sha256Tree(const fs::path& dir);

// The program `name` as the shell would find it: through PATH, or as given when it holds a
// '/'. Empty when there is no such executable file.
fs::path FindProgram(const std::string& name);

// True when `relative` is a plain relative path that stays inside its root (no "..", not
// absolute, no empty components) — used to refuse hostile bundle manifests.
bool IsSafeRelativePath(const std::string& relative);

}  // namespace relume
