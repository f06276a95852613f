#pragma once
// Tone curves, the sRGB encode and the automatic exposure of the ToneMap node
// (docs/tone_map.md). GLSL twin: shaders/include/tone_map.glsl (same formulas, same
// operation order, `lw_` prefix).
#include <algorithm>
#include <array>
#include <cmath>
#include <concepts>
#include <numbers>

#include <glm/glm.hpp>

#include "shared_constants.h"

namespace lw {

// Order = the `operator` parameter's choices = the shader's operator index.
enum class ToneOperator { Aces = LW_TONE_ACES, Reinhard = LW_TONE_REINHARD, Clamp = LW_TONE_CLAMP };
inline constexpr std::array<const char*, 3> kToneOperatorNames{"aces", "reinhard", "clamp"};

// Narkowicz 2015, "ACES Filmic Tone Mapping Curve": a rational fit of the ACES RRT + ODT,
// clamped to [0, 1].
template <std::floating_point T>
T acesFitted(T x) {
    return std::clamp(x * (T(2.51) * x + T(0.03)) / (x * (T(2.43) * x + T(0.59)) + T(0.14)), T(0), T(1));
}

template <std::floating_point T>
T reinhard(T x) {
    return x / (T(1) + x);
}

// Linear [0, 1] to the sRGB transfer curve (IEC 61966-2-1).
template <std::floating_point T>
T srgbEncode(T linear) {
    return linear <= T(0.0031308) ? T(12.92) * linear : T(1.055) * std::pow(linear, T(1) / T(2.4)) - T(0.055);
}

// Display value in [0, 1], sRGB-encoded, of linear radiance scaled by 2^EV (exposureScale).
// Negative radiance counts as black.
template <std::floating_point T>
glm::vec<3, T> toneMap(const glm::vec<3, T>& radiance, T exposureScale, ToneOperator op) {
    glm::vec<3, T> display;
    for (int c = 0; c < 3; ++c) {
        const T x = std::max(radiance[c] * exposureScale, T(0));
        const T curve = op == ToneOperator::Aces ? acesFitted(x) : op == ToneOperator::Reinhard ? reinhard(x) : std::min(x, T(1));
        display[c] = srgbEncode(curve);
    }
    return display;
}

// --- automatic exposure -----------------------------------------------------------------

// The meter averages ln L over the pixels whose luminance reaches the floor, clamped to the
// ceiling. Below the floor a pixel carries no exposure information: black (a shadow under
// delta lights alone is exactly 0), negative, NaN. 1e-4 is ~11 stops under the default key,
// already black on an 8-bit display. The ceiling only catches +inf.
inline constexpr double kMeteredLuminanceFloor = LW_METERED_LUMINANCE_FLOOR;
inline constexpr double kMeteredLuminanceCeiling = LW_METERED_LUMINANCE_CEILING;

// Rec. 709 / linear sRGB luminance.
template <std::floating_point T>
T luminance(const glm::vec<3, T>& radiance) {
    return T(0.2126) * radiance.r + T(0.7152) * radiance.g + T(0.0722) * radiance.b;
}

// Whether the meter counts a pixel of this radiance: its luminance reaches the floor.
template <std::floating_point T>
bool isMetered(const glm::vec<3, T>& radiance) {
    return luminance(radiance) >= T(kMeteredLuminanceFloor);
}

// ln of the luminance clamped to the ceiling: what the meter averages over metered pixels.
template <std::floating_point T>
T meteredLogLuminance(const glm::vec<3, T>& radiance) {
    return std::log(std::min(luminance(radiance), T(kMeteredLuminanceCeiling)));
}

// EV that maps the log-average luminance exp(meanLog) to `key`, plus `compensation` EV:
// log2(key / exp(meanLog)) + compensation.
template <std::floating_point T>
T autoExposureEv(T meanLog, T key, T compensation) {
    return std::log2(key) - meanLog * T(std::numbers::log2e) + compensation;
}

}  // namespace lw
