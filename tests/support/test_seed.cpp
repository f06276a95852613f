#include "test_seed.hpp"

#include <charconv>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <string_view>

#include <gtest/gtest.h>

namespace lw::test {
namespace {

// The draws of the running test: reset when a test starts (each --gtest_repeat round too).
struct TestDraws {
    bool started = false;
    uint32_t first = 0;
    uint32_t count = 0;
};

TestDraws& draws() {
    static TestDraws state;
    return state;
}

class ResetDrawsAtTestStart : public ::testing::EmptyTestEventListener {
    void OnTestStart(const ::testing::TestInfo&) override { draws() = {}; }
};

[[maybe_unused]] const bool listenerAppended =
    (::testing::UnitTest::GetInstance()->listeners().Append(new ResetDrawsAtTestStart), true);

// 32-bit FNV-1a: a stable seed per test name, on every compiler and run.
uint32_t nameHash(std::string_view text) {
    uint32_t hash = 2166136261u;
    for (const unsigned char c : text) {
        hash ^= c;
        hash *= 16777619u;
    }
    return hash;
}

std::string runningTestName() {
    const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
    return info ? std::string(info->test_suite_name()) + "." + info->name() : std::string();
}

uint32_t firstSeed() {
    const char* requested = std::getenv("LIGHTWARP_TEST_SEED");
    const std::string_view mode = requested ? requested : "";
    if (mode.empty()) return nameHash(runningTestName());
    if (mode == "random") return std::random_device{}();
    uint32_t seed = 0;
    const auto [end, error] = std::from_chars(mode.data(), mode.data() + mode.size(), seed);
    if (error != std::errc() || end != mode.data() + mode.size()) {
        ADD_FAILURE() << "LIGHTWARP_TEST_SEED must be a 32-bit number or 'random', got '" << mode << "'";
        return nameHash(runningTestName());
    }
    return seed;
}

}  // namespace

uint32_t testSeed() {
    TestDraws& state = draws();
    if (!state.started) {
        state = {true, firstSeed(), 0};
        ::testing::Test::RecordProperty("seed", std::to_string(state.first));
        std::printf("seed %u (replay with LIGHTWARP_TEST_SEED=%u)\n", state.first, state.first);
        std::fflush(stdout);
    }
    // Later draws step by the golden ratio's 32-bit fraction: distinct, and reproduced by the first.
    return state.first + 0x9e3779b9u * state.count++;
}

}  // namespace lw::test
