#pragma once
// Output files are written to a temporary file beside the target and renamed into place, so a
// failure never leaves a half-written result.
#include <string>

namespace hinfcon {

// Writes `content` to `path` atomically (temporary file + rename). Throws ConfigError naming the
// path when the directory is missing or not writable.
void write_file_atomic(const std::string& path, const std::string& content);
// Creates the directory (and parents) if missing; throws ConfigError when it cannot.
void ensure_directory(const std::string& path);

}  // namespace hinfcon
