// Known failures in GoogleTest checks (the convention is described in tests/CMakeLists.txt).
//
// A registered known failure's ctest entry sets HYBRIDSPH_KNOWN_FAILURE=1. In that mode the one
// check that fails for the stated reason asserts instead that its figure lies in the band
// measured for it (written next to the band with its source), and every other check of the
// test runs as usual:
//
//   if (known_failure_mode())
//     EXPECT_PRED_FORMAT2(in_band, max_interior, (Band{0.035, 0.06}));  // measured: ...
//   else
//     EXPECT_LE(max_interior, eta);
//
// So the entry fails when the figure leaves its band either way (the physics was fixed: make it
// an ordinary test again; or it got worse), and when the run crashes, aborts or finds no file,
// which an entry marked as an expected failure would count as passing.
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>

namespace hybridsph::testing {

/// Whether this run is a registered known failure (HYBRIDSPH_KNOWN_FAILURE set and not "0").
inline bool known_failure_mode() {
  const char* e = std::getenv("HYBRIDSPH_KNOWN_FAILURE");
  return e != nullptr && *e != '\0' && std::strcmp(e, "0") != 0;
}

/// A measured figure's band, [lo, hi].
struct Band {
  double lo = 0.0, hi = 0.0;
};

/// How many bands this process asserted: tests/mpi/mpi_main.cpp fails a known-failure run that
/// asserted none (its check was never reached, or its gtest filter matched no test).
inline int bands_asserted = 0;

/// For EXPECT_PRED_FORMAT2: `value` lies in `band` (a NaN does not).
inline ::testing::AssertionResult in_band(const char* value_expr, const char* /*band_expr*/,
                                          double value, Band band) {
  ++bands_asserted;
  if (value >= band.lo && value <= band.hi) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << "known failure: " << value_expr << " = " << value << " is outside its measured band ["
         << band.lo << ", " << band.hi
         << "] (the figure moved: if the check now passes, make it an ordinary test again)";
}

}  // namespace hybridsph::testing
