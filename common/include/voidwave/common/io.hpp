#pragma once
// Output files are written atomically (DESIGN.md "Outputs"): to a temporary file beside
// the target, flushed, then renamed over it, so a killed run never leaves a half-written
// file that looks complete.
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace voidwave {

// Throws std::runtime_error naming the path when the file cannot be written.
void write_file_atomically(const std::filesystem::path& path, std::string_view content);

// 64-bit FNV-1a of `bytes`, continued from `h`: detects any changed, lost or added byte
// with probability 1 - 2^-64; a checksum against accidents (a truncated copy, a flipped
// bit), not an attack. Scene hashes, pipeline step keys, checkpoint checksums.
inline constexpr std::uint64_t kFnv1aOffsetBasis = 14695981039346656037ull;
std::uint64_t fnv1a(std::string_view bytes, std::uint64_t h = kFnv1aOffsetBasis);

// 16 hex digits of fnv1a(text).
std::string fnv1a_hex(std::string_view text);

// The machine's physical memory, sysconf(_SC_PHYS_PAGES) * page size [B]; 0 if unknown.
// Memory estimates (stability maps, DEM beds) refuse work past half of it before it starts.
double physical_memory_bytes();

// The cores this process may run on (sched_getaffinity; at least 1): what side-by-side
// runs divide.
int available_cores();

}  // namespace voidwave
