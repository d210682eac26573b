#pragma once

// Every reader of colav's files reads through these: only regular files (a folder, a named pipe
// or a device such as /dev/zero is refused before anything is read, so nothing blocks or reads
// forever), each kind of file with a size limit checked before its bytes are allocated.

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

#include "colav/core/result.hpp"

namespace colav::io {

/// The size limits of the readers (see resources/guide/formats.md).
inline constexpr std::uintmax_t kMiB = std::uintmax_t{1} << 20;
inline constexpr std::uintmax_t kMaxScenarioBytes = 16 * kMiB;
inline constexpr std::uintmax_t kMaxParamsBytes = 1 * kMiB;
inline constexpr std::uintmax_t kMaxImageBytes = 64 * kMiB;
inline constexpr std::uintmax_t kMaxMovingAiBytes = 64 * kMiB;
inline constexpr std::uintmax_t kMaxCarmenBytes = 1024 * kMiB;  ///< the file, and gzip's output
inline constexpr std::uintmax_t kMaxRecordingBytes = 2048 * kMiB;

/// "is a folder", "is a named pipe (FIFO)", ... for what `path` is when it is no regular file,
/// or the error of looking. Empty when it is a regular file (symbolic links followed).
[[nodiscard]] Status checkRegularFile(const std::filesystem::path& path, std::string_view what);

/// The whole of the regular file `path`, at most `max_bytes` long. `what` names the kind of
/// file in messages ("scenario file"): "F: is a folder, expected a scenario file", "F: is
/// 20971520 bytes, more than the 16 MiB a scenario file may have".
[[nodiscard]] Result<std::string> readRegularFile(const std::filesystem::path& path,
                                                  std::string_view what, std::uintmax_t max_bytes);

/// "16 MiB", "512 KiB", "100 bytes": a limit as messages and the guide state it.
[[nodiscard]] std::string bytesText(std::uintmax_t bytes);

}  // namespace colav::io
