#pragma once
// Tone curves and the sRGB encode of the ToneMap node (docs/tone_map.md). GLSL twin:
// shaders/include/tone_map.glsl (same formulas, same operation order, `lw_` prefix).
#include <algorithm>
#include <array>
#include <cmath>
#include <concepts>

#include <glm/glm.hpp>

namespace lw {

// Order = the `operator` parameter's choices = the shader's operator index.
enum class ToneOperator { Aces, Reinhard, Clamp };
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

}  // namespace lw
