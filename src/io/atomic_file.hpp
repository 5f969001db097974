// Atomic file output: write to a temporary file in the same directory, flush
// and fsync it, then rename it over the target. A crash or kill -9 at any
// moment leaves either the old file or the new one, never a torn one.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

namespace packwave {

/// Write `content` to `path` atomically. Throws IoError on failure, in which
/// case `path` is unchanged.
void write_file_atomically(const std::filesystem::path& path, std::string_view content);

/// Read a whole file. Throws InputError naming the path when it cannot be read.
[[nodiscard]] std::string read_file(const std::filesystem::path& path);

}  // namespace packwave
