#version 450
// Writes the GLSL value of every constant of shaders/include/shared_constants.h as a 32-bit
// word (floats by their bits), in the order of tests/test_shared_constants.cpp, which compares
// them with the C++ names; values[0] is how many follow.
#include "include/shared_constants.h"

layout(local_size_x = 1) in;

layout(set = 0, binding = 0, std430) writeonly buffer Words {
    uint values[];
} words;

uint count = 0u;
void putInt(int value) { words.values[1u + count++] = uint(value); }
void putUint(uint value) { words.values[1u + count++] = value; }
void putFloat(float value) { words.values[1u + count++] = floatBitsToUint(value); }

void main() {
    putInt(LW_MATERIAL_LAMBERT);
    putInt(LW_MATERIAL_GLOSSY);
    putInt(LW_MATERIAL_MIRROR);
    putInt(LW_MATERIAL_TOON);
    putInt(LW_MATERIAL_LIT_SPHERE);
    putInt(LW_LIGHT_DIRECTIONAL);
    putInt(LW_LIGHT_POINT);
    putInt(LW_FORM_FORWARD);
    putInt(LW_FORM_JACOBIAN);
    putInt(LW_FORM_MIS);
    putInt(LW_PROFILE_COMPRESS);
    putInt(LW_PROFILE_SIGNED);
    putInt(LW_WARP_WEIGHT_BRIGHTNESS);
    putInt(LW_WARP_WEIGHT_JACOBIAN);
    putUint(LW_POOL_GROUPS);
    putUint(LW_POOL_FRAMES);
    putUint(LW_POOL_BLOCK_SALT);
    putFloat(LW_COSINE_CONTROL_FALLOFF);
    putFloat(LW_GLOSSY_CONTROL_FALLOFF);
    putInt(LW_CONTROL_TAPS);
    const float tapWeights[LW_CONTROL_TAPS] = float[](LW_CONTROL_TAP_WEIGHT_LIST);
    for (int j = 0; j < LW_CONTROL_TAPS; ++j) putFloat(tapWeights[j]);
    putInt(LW_LIGHT_CHILDREN);
    putFloat(LW_REFINE_SHARE);
    putInt(LW_TONE_ACES);
    putInt(LW_TONE_REINHARD);
    putInt(LW_TONE_CLAMP);
    putFloat(LW_METERED_LUMINANCE_FLOOR);
    putFloat(LW_METERED_LUMINANCE_CEILING);
    putUint(LW_EXPOSURE_MANUAL);
    putUint(LW_EXPOSURE_COVERED);
    putUint(LW_EXPOSURE_ALL_PIXELS);
    words.values[0] = count;
}
