// DFSPH's exact error sum (ExactErrorSum, src/methods/dfsph/phases.hpp): each error rounded to a
// multiple of 2^-32 as llround(ldexp(e, 32)) would round it (half away from zero), capped to
// [0, 1], summed as an integer. The add() avoids the two library calls; this checks it rounds
// every value, the halfway ones included, to llround's integer.
#include "methods/dfsph/phases.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

namespace hybridsph {
namespace {

/// The rounded sum the solver's first version made, with the library's llround and ldexp.
double reference_average(const std::vector<double>& errors) {
  std::int64_t sum = 0;
  for (const double e : errors)
    sum += std::llround(std::ldexp(std::min(std::max(e, 0.0), ExactErrorSum::kCap), 32));
  return std::ldexp(static_cast<double>(sum), -32) / static_cast<double>(errors.size());
}

TEST(DfsphErrorSum, RoundsAsLlroundOfLdexp) {
  std::vector<double> errors = {0.0, 1.0, 2.0, -0.5, 0x1p-33, 0x1p-34, 0x1p-32, 0.5, 0.25};
  for (std::int64_t k : {0LL, 1LL, 2LL, 12345LL, 4294967294LL})  // exactly halfway: (k + 1/2) 2^-32
    errors.push_back((static_cast<double>(k) + 0.5) * 0x1p-32);
  std::mt19937_64 rng(20261218);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  for (int n = 0; n < 20000; ++n) errors.push_back(std::pow(uniform(rng), 6.0));
  // One value at a time (a mismatch names it) and all of them together.
  for (const double e : errors) {
    ExactErrorSum one;
    one.add(e);
    EXPECT_EQ(one.average(), reference_average({e})) << "error " << e;
  }
  ExactErrorSum all;
  for (const double e : errors) all.add(e);
  EXPECT_EQ(all.average(), reference_average(errors));
}

}  // namespace
}  // namespace hybridsph
