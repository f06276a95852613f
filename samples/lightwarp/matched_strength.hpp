#pragma once
// `auto` strengths (docs/techniques.md, "Matched enhancement"): a technique's strength chosen
// for the view so that its local contrast gain against the unwarped image (r = 5, the
// report's measure) reaches a target, with the mean luminance kept within 5 % of the
// unwarped image's, or (RenderSetup::compensateLuminance) compensated in the panel instead. Chosen once before the frames that are kept, from renders of the same
// first frames (the same random numbers at every trial), so the accumulated image never
// changes strength.
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "lightwarp/image_metrics.hpp"
#include "render_run.hpp"
#include "techniques.hpp"

namespace lw::cli {

// The largest change of mean luminance an auto strength may make.
inline constexpr double kLuminanceTolerance = 0.05;
// With the luminance compensated, the largest compensation, in stops either way: beyond it a
// technique changes the lighting rather than enhancing it.
inline constexpr double kLargestCompensationEv = 0.5;

// The technique whose strength "node.param=auto" asks to choose, or nullptr when `assignment`
// is not an `auto` strength (then it is an ordinary --set).
const Technique* autoStrengthTechnique(const std::string& assignment);
// "--target-contrast": a finite number above 1; throws lw::Error naming the option.
double parseTargetContrast(const std::string& text);

struct StrengthChoice {
    const Technique* technique;
    double target;          // the gain sought: its node's target_contrast
    double strength;        // set on its strength parameters
    double gain;            // local contrast ratio at r = 5 against unwarped, at that strength
    double luminanceRatio;  // mean luminance ratio against unwarped
    bool reached;           // the gain is the target's (to 0.5 %) with the luminance within 5 % (or compensated)
    uint32_t renders;       // trial renders it took
    // RenderSetup::compensateLuminance: the offset its panel's ToneMap adds to the unwarped EV,
    // -log2(luminanceRatio); 0 without.
    double compensationEv = 0.0;
};

// Chooses the strength of every technique in setup.autoStrengths, renders of `frames` frames
// each, and sets it on its node (and with setup.compensateLuminance the exposure offset on its
// panel's ToneMap). Throws lw::Error when validation reported anything; returns
// nothing when `stopRequested` said stop.
std::optional<std::vector<StrengthChoice>> chooseStrengths(GraphRunner& runner, RenderSetup& setup, uint32_t frames,
                                                           const std::function<bool()>& stopRequested);

// renderAndRead (render_run.hpp) with the auto strengths of setup.autoStrengths chosen first,
// in the same graph; `choices` is empty when there is none, and when interrupted.
struct MatchedRender {
    RenderResult result;
    std::optional<std::vector<StrengthChoice>> choices;
};
MatchedRender renderMatched(RenderSetup& setup, uint32_t frames, const std::vector<std::string>& slots);

// The report's "matched" section (docs/reports.md) and the summary line's part.
nlohmann::ordered_json toJson(std::span<const StrengthChoice> choices, double targetContrast);
std::string choicesText(std::span<const StrengthChoice> choices);
// "0.779", or "0.350 (target not reached)".
std::string strengthText(const StrengthChoice& choice);

}  // namespace lw::cli
