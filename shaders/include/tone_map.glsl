// Tone curves and the sRGB encode, GLSL twin of passes/include/lightwarp/tone_map_math.hpp
// (docs/tone_map.md).
#ifndef LW_TONE_MAP_GLSL
#define LW_TONE_MAP_GLSL

// The `operator` parameter's choices, in order.
const int LW_TONE_ACES = 0;
const int LW_TONE_REINHARD = 1;
const int LW_TONE_CLAMP = 2;

// Narkowicz 2015 fit of the ACES RRT + ODT, clamped to [0, 1].
float lw_acesFitted(float x) {
    return clamp(x * (2.51 * x + 0.03) / (x * (2.43 * x + 0.59) + 0.14), 0.0, 1.0);
}

float lw_reinhard(float x) {
    return x / (1.0 + x);
}

// Linear [0, 1] to the sRGB transfer curve (IEC 61966-2-1).
float lw_srgbEncode(float linear) {
    return linear <= 0.0031308 ? 12.92 * linear : 1.055 * pow(linear, 1.0 / 2.4) - 0.055;
}

// Display value in [0, 1], sRGB-encoded, of linear radiance scaled by 2^EV (exposureScale).
// Negative radiance counts as black.
vec3 lw_toneMap(vec3 radiance, float exposureScale, int op) {
    vec3 display;
    for (int c = 0; c < 3; ++c) {
        float x = max(radiance[c] * exposureScale, 0.0);
        float curve = op == LW_TONE_ACES ? lw_acesFitted(x) : op == LW_TONE_REINHARD ? lw_reinhard(x) : min(x, 1.0);
        display[c] = lw_srgbEncode(curve);
    }
    return display;
}

#endif
