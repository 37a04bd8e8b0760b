// HugePageAllocator (include/hybridsph/huge_pages.hpp): arrays from 2 MiB up live in their own
// mapping, which starts on a 2 MiB boundary; smaller ones take the ordinary allocator. A vector
// keeps its contents through growth across the threshold and through swaps, and a freed mapping
// can be mapped again.
#include "hybridsph/huge_pages.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <numeric>

namespace hybridsph {
namespace {

constexpr std::size_t kLarge = (std::size_t{3} << 20) / sizeof(std::uint32_t) + 7;  // > 3 MiB

TEST(HugePages, LargeArraysStartOnAHugePageAndKeepTheirContents) {
  HugeVector<std::uint32_t> v(kLarge);
  std::iota(v.begin(), v.end(), 0u);
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(v.data()) % HugePageAllocator<std::uint32_t>::kMin,
            0u);
#endif
  for (std::size_t k = 0; k < v.size(); k += 4099) ASSERT_EQ(v[k], k);
  EXPECT_EQ(v.back(), kLarge - 1);
}

TEST(HugePages, GrowthAcrossTheThresholdAndSwapsKeepContents) {
  HugeVector<std::uint32_t> v(1000);
  std::iota(v.begin(), v.end(), 0u);
  v.resize(kLarge, 7u);  // from the ordinary allocator into a mapping: copied
  for (std::size_t k = 0; k < 1000; ++k) ASSERT_EQ(v[k], k);
  EXPECT_EQ(v[kLarge - 1], 7u);
  HugeVector<std::uint32_t> w;
  w.swap(v);
  EXPECT_TRUE(v.empty());
  ASSERT_EQ(w.size(), kLarge);
  EXPECT_EQ(w[999], 999u);
  w.resize(10);
  w.shrink_to_fit();  // from the mapping back to the ordinary allocator
  EXPECT_EQ(w[9], 9u);
}

TEST(HugePages, FreedMappingsCanBeMappedAgain) {
  for (int round = 0; round < 20; ++round) {
    HugeVector<double> v(kLarge, static_cast<double>(round));
    ASSERT_EQ(v[kLarge / 2], static_cast<double>(round));
  }
}

}  // namespace
}  // namespace hybridsph
