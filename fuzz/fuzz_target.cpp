// One libFuzzer program per target of harness.hpp, chosen at build time
// (LIGHTWARP_FUZZ_TARGET). Rejections are lw::Error; everything else reaches libFuzzer.
#include <cstddef>
#include <cstdint>

#include "harness.hpp"
#include "lightwarp/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    static const lw::fuzz::Target& target = lw::fuzz::target(LIGHTWARP_FUZZ_TARGET);
    try {
        target.run({data, size});
    } catch (const lw::Error&) {
    }
    return 0;
}
