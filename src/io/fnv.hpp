// FNV-1a, 64 bits: the hash of the run identity's case hash and of the checkpoint digests.
// Private to src/io/.
#pragma once

#include <cstddef>
#include <cstdint>

namespace hybridsph::io {

inline constexpr std::uint64_t kFnvOffset = 0xcbf29ce484222325ULL;

/// FNV-1a over `n` bytes, continuing from `h`.
inline std::uint64_t fnv(const void* bytes, std::size_t n, std::uint64_t h = kFnvOffset) {
  const auto* p = static_cast<const unsigned char*>(bytes);
  for (std::size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 0x100000001b3ULL;
  return h;
}

}  // namespace hybridsph::io
