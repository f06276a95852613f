#pragma once
// Seeds of the randomized tests (docs/testing.md). By default every test draws the same seeds on
// every run: the first is a hash of the test's full name, so two CI runs of one commit test the
// same inputs. LIGHTWARP_TEST_SEED=N replays a printed seed; LIGHTWARP_TEST_SEED=random draws a
// fresh one per test (and per --gtest_repeat round), which scripts/explore.sh uses to search.
#include <cstdint>

namespace lw::test {

// The running test's k-th seed: its first seed (the one printed, "seed N (replay with
// LIGHTWARP_TEST_SEED=N)") for k = 0, a distinct seed derived from it for later k.
uint32_t testSeed();

}  // namespace lw::test
