// The constants the host shares with the shaders (shaders/include/shared_constants.h): the
// values the GLSL sees, written by tests/shaders/shared_constants.comp, against the C++ names
// the host code uses. Both come from the one header; this catches a C++ name that stops being
// defined from it, and a literal the two languages read differently.
#include <bit>
#include <cstdint>
#include <string>
#include <vector>

#include "gpu_test.hpp"
#include "lightwarp/environment_lights.hpp"
#include "lightwarp/environment_sampling.hpp"
#include "lightwarp/lighting_types.hpp"
#include "lightwarp/pipeline.hpp"
#include "lightwarp/resources.hpp"
#include "lightwarp/tone_map_math.hpp"
#include "lightwarp/warp.hpp"
#include "tone_map.hpp"

namespace lw {
namespace {

using SharedConstants = test::GpuTest;

// A constant as the shader writes it: integers and enums as their value, floats (the C++
// doubles rounded to the shader's float) by their bits.
struct Expected {
    std::string name;
    uint32_t word;
};

template <class Enum>
Expected enumValue(const char* name, Enum value) {
    return {name, static_cast<uint32_t>(value)};
}
Expected integer(const char* name, int64_t value) { return {name, static_cast<uint32_t>(value)}; }
Expected real(const char* name, double value) { return {name, std::bit_cast<uint32_t>(static_cast<float>(value))}; }

// In the order of shared_constants.comp.
std::vector<Expected> cppConstants() {
    std::vector<Expected> expected{
        enumValue("LW_MATERIAL_LAMBERT", ShadingModel::Lambert),
        enumValue("LW_MATERIAL_GLOSSY", ShadingModel::Glossy),
        enumValue("LW_MATERIAL_MIRROR", ShadingModel::Mirror),
        enumValue("LW_MATERIAL_TOON", ShadingModel::Toon),
        enumValue("LW_MATERIAL_LIT_SPHERE", ShadingModel::LitSphere),
        enumValue("LW_LIGHT_DIRECTIONAL", LightType::Directional),
        enumValue("LW_LIGHT_POINT", LightType::Point),
        enumValue("LW_FORM_FORWARD", EnvironmentForm::Forward),
        enumValue("LW_FORM_JACOBIAN", EnvironmentForm::Jacobian),
        enumValue("LW_FORM_MIS", EnvironmentForm::Mis),
        enumValue("LW_PROFILE_COMPRESS", WarpProfile::Compress),
        enumValue("LW_PROFILE_SIGNED", WarpProfile::Signed),
        enumValue("LW_WARP_WEIGHT_BRIGHTNESS", WarpWeight::Brightness),
        enumValue("LW_WARP_WEIGHT_JACOBIAN", WarpWeight::Jacobian),
        integer("LW_POOL_GROUPS", kPoolGroups),
        integer("LW_POOL_FRAMES", kPoolFrames),
        integer("LW_POOL_BLOCK_SALT", kPoolBlockSalt),
        real("LW_COSINE_CONTROL_FALLOFF", kCosineControlFalloff),
        real("LW_GLOSSY_CONTROL_FALLOFF", kGlossyControlFalloff),
        integer("LW_CONTROL_TAPS", kControlTaps),
    };
    for (size_t j = 0; j < kControlTapWeights.size(); ++j)
        expected.push_back(real(("LW_CONTROL_TAP_WEIGHT_LIST[" + std::to_string(j) + "]").c_str(), kControlTapWeights[j]));
    expected.insert(expected.end(), {
                                        integer("LW_LIGHT_CHILDREN", kEnvironmentLightChildren),
                                        real("LW_REFINE_SHARE", kLightRefineShare),
                                        enumValue("LW_TONE_ACES", ToneOperator::Aces),
                                        enumValue("LW_TONE_REINHARD", ToneOperator::Reinhard),
                                        enumValue("LW_TONE_CLAMP", ToneOperator::Clamp),
                                        real("LW_METERED_LUMINANCE_FLOOR", kMeteredLuminanceFloor),
                                        real("LW_METERED_LUMINANCE_CEILING", kMeteredLuminanceCeiling),
                                        enumValue("LW_EXPOSURE_MANUAL", ExposureSource::Manual),
                                        enumValue("LW_EXPOSURE_COVERED", ExposureSource::CoveredPixels),
                                        enumValue("LW_EXPOSURE_ALL_PIXELS", ExposureSource::AllPixels),
                                    });
    return expected;
}

TEST_F(SharedConstants, GlslValuesEqualTheCppNames) {
    const std::vector<Expected> expected = cppConstants();
    constexpr uint32_t kCapacity = 256;  // words: room for a shader that lists more constants than this test
    Buffer words(context(), {kCapacity * sizeof(uint32_t), VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT},
                 "words");
    ComputePipeline pipeline(context(), compiler(), "shared_constants.comp");
    DescriptorArena arena(context());
    context().submitAndWait([&](VkCommandBuffer cmd) {
        pipeline.dispatchBytes(cmd, arena, {DescriptorResource::buffer("words", words.handle())}, nullptr, 0, 1, 1, 1);
    });
    const auto values = fromBytes<uint32_t>(readBuffer(context(), words));
    ASSERT_EQ(values.size(), kCapacity);
    ASSERT_EQ(values[0], expected.size()) << "shared_constants.comp and this test list different constants";
    for (size_t i = 0; i < expected.size(); ++i)
        EXPECT_EQ(values[i + 1], expected[i].word) << expected[i].name << " (word " << i << ")";
}

}  // namespace
}  // namespace lw
