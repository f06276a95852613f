// Tone curves, the sRGB encode and the automatic exposure, GLSL twin of
// passes/include/lightwarp/tone_map_math.hpp (docs/tone_map.md).
#ifndef LW_TONE_MAP_GLSL
#define LW_TONE_MAP_GLSL

#include "shared_constants.h"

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

// --- automatic exposure -----------------------------------------------------------------

const float LW_LOG2E = 1.4426950408889634;

// Rec. 709 / linear sRGB luminance.
float lw_luminance(vec3 radiance) {
    return 0.2126 * radiance.r + 0.7152 * radiance.g + 0.0722 * radiance.b;
}

// lw::isMetered: the meter counts pixels whose luminance reaches the floor (not black,
// negative or NaN).
bool lw_isMetered(vec3 radiance) {
    return lw_luminance(radiance) >= LW_METERED_LUMINANCE_FLOOR;
}

// ln of the luminance clamped to the ceiling: what the meter averages over metered pixels.
float lw_meteredLogLuminance(vec3 radiance) {
    return log(min(lw_luminance(radiance), LW_METERED_LUMINANCE_CEILING));
}

// log2(key / exp(meanLog)) + compensation.
float lw_autoExposureEv(float meanLog, float key, float compensation) {
    return log2(key) - meanLog * LW_LOG2E + compensation;
}

// The node's `exposure` buffer (std430), twin of lw::ExposureRecord in passes/tone_map.hpp.
struct LwExposureRecord {
    float ev;               // exposure applied: radiance x 2^ev
    float logAverage;       // exp(mean ln L) of the metered pixels; 0 in manual mode
    uint meteredPixels;     // pixels the average is over; 0 in manual mode
    uint source;            // LW_EXPOSURE_*
};

// One meter invocation's partial sums over its metered pixels (std430, 16 bytes).
struct LwMeterPartial {
    float coveredLogSum;  // sum of ln L over the covered ones
    float allLogSum;      // sum of ln L over all of them
    uint coveredCount;
    uint allCount;
};

// A pixel is a surface pixel when the lighting pass wrote alpha 1 (background: 0).
bool lw_isCovered(float alpha) {
    return alpha > 0.5;
}

#endif
