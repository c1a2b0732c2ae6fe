#pragma once
// Output files are written atomically (DESIGN.md "Outputs"): to a temporary file beside
// the target, flushed, then renamed over it, so a killed run never leaves a half-written
// file that looks complete.
#include <filesystem>
#include <string>
#include <string_view>

namespace voidwave {

// Throws std::runtime_error naming the path when the file cannot be written.
void write_file_atomically(const std::filesystem::path& path, std::string_view content);

// 16 hex digits of the 64-bit FNV-1a hash of `text` (scene hashes, pipeline step keys).
std::string fnv1a_hex(std::string_view text);

}  // namespace voidwave
