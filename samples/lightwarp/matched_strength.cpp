#include "matched_strength.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "interrupt.hpp"
#include "lightwarp/error.hpp"
#include "render_run.hpp"
#include "render_setup.hpp"

namespace lw::cli {
namespace {

constexpr uint32_t kContrastRadius = 5;
constexpr uint32_t kMaxTrials = 16;
// Close enough: h (below) within 0.005, the gain within 0.5 % of the target.
constexpr double kGainTolerance = 0.005;

// How far a trial is from being the choice: h = max(log(gain / target), |luminance ratio - 1| -
// tolerance). h < 0 while the gain is below the target and the luminance within its tolerance;
// the strength is the first root of h, where the first of the two is reached. Both grow with
// the strength from h(0) < 0 (strength 0 changes nothing: gain 1, luminance 1). With the
// luminance compensated (the panel scaled to the unwarped mean) the bound is the largest
// compensation, |log2(luminance ratio)| <= kLargestCompensationEv: the gain is a ratio of
// log-luminance deviations, which a constant factor does not change.
// The luminance's part of h: <= 0 while the luminance is within its bound.
double luminanceExcess(double luminanceRatio, bool compensated) {
    return compensated ? std::abs(std::log2(luminanceRatio)) - kLargestCompensationEv
                       : std::abs(luminanceRatio - 1.0) - kLuminanceTolerance;
}
double excess(double gain, double luminanceRatio, double target, bool compensated) {
    return std::max(std::log(gain / target), luminanceExcess(luminanceRatio, compensated));
}

struct Search {
    const Technique* technique;
    double target;    // its node's target_contrast
    double largest;   // the parameter's largest value
    double strength;  // the next trial's
    // The strongest trial so far with h <= 0 (strength 0 before any), and the weakest with h > 0.
    StrengthChoice below;
    std::optional<std::pair<double, double>> above;  // strength, h
    double belowExcess = 0;
    int lastSide = 0;  // which end the last trial replaced: -1 below, 1 above
    uint32_t trials = 0;
    // The trial with the largest gain among those with h <= 0: the choice when no trial is
    // within the tolerances (a technique whose gain peaks below the target).
    StrengthChoice best;
    std::optional<StrengthChoice> chosen;
};

double paramBound(const RenderSetup& setup, const Technique& technique, bool largest) {
    const Node& node = setup.nodes.node(technique.strengthNode);
    for (const ParamInfo& info : node.typeInfo().params)
        if (info.name == technique.strengthParams[0])
            return largest ? info.max.value_or(info.defaultValue.get<double>()) : info.defaultValue.get<double>();
    throw Error(std::string(technique.strengthNode) + " has no parameter " + technique.strengthParams[0]);
}

bool setStrength(RenderSetup& setup, const Technique& technique, double strength) {
    bool rebuild = false;
    for (const char* param : technique.strengthParams)
        if (param) rebuild = setup.setParam(technique.strengthNode, param, strength) || rebuild;
    return rebuild;
}

// Takes a trial's measures at search.strength and picks the next strength: doubling from the
// default until h > 0 brackets the root, then regula falsi with the Illinois rule (it keeps the
// bracket, so a noisy or flat stretch cannot throw it out). Chooses a trial within the
// tolerances, or at the end the trial of the largest gain with h <= 0 (the target not reached).
void advance(Search& search, double gain, double luminanceRatio, double target, bool compensated) {
    const double h = excess(gain, luminanceRatio, target, compensated);
    const StrengthChoice trial{search.technique, search.target, search.strength, gain, luminanceRatio, false, ++search.trials};
    const bool luminanceWithin = luminanceExcess(luminanceRatio, compensated) <= 0;
    if ((h <= 0 && h > -kGainTolerance) || (h > 0 && h < kGainTolerance && luminanceWithin)) {
        search.chosen = trial;
        search.chosen->reached = std::abs(std::log(gain / target)) < kGainTolerance && luminanceWithin;
        return;
    }
    if (h <= 0) {
        search.below = trial, search.belowExcess = h;
        if (gain > search.best.gain) search.best = trial;
    } else {
        search.above = std::pair{search.strength, h};
    }
    const bool atLargest = !search.above && search.strength >= search.largest;
    if (atLargest || search.trials >= kMaxTrials) {
        search.chosen = search.best;
        return;
    }
    if (!search.above) {
        search.strength = std::min(2 * search.strength, search.largest);
        return;
    }
    // Regula falsi between below (h < 0) and above (h > 0); Illinois: halve the h of the end
    // that stayed twice in a row.
    auto& [aboveStrength, aboveExcess] = *search.above;
    if (h <= 0 && search.lastSide == -1) aboveExcess /= 2;
    if (h > 0 && search.lastSide == 1) search.belowExcess /= 2;
    search.lastSide = h > 0 ? 1 : -1;
    search.strength =
        (search.below.strength * aboveExcess - aboveStrength * search.belowExcess) / (aboveExcess - search.belowExcess);
}

}  // namespace

const Technique* autoStrengthTechnique(const std::string& assignment) {
    const size_t dot = assignment.find('.'), equals = assignment.find('=');
    if (dot == std::string::npos || equals == std::string::npos || assignment.substr(equals + 1) != "auto") return nullptr;
    const std::string node = assignment.substr(0, dot), param = assignment.substr(dot + 1, equals - dot - 1);
    for (const Technique& technique : techniques())
        if (technique.strengthNode && node == technique.strengthNode)
            for (const char* strength : technique.strengthParams)
                if (strength && param == strength) return &technique;
    return nullptr;
}

double parseTargetContrast(const std::string& text) {
    char* end = nullptr;
    const double value = std::strtod(text.c_str(), &end);
    if (text.empty() || *end != '\0' || !std::isfinite(value) || !(value > 1.0) || value > 10.0)
        throw Error("--target-contrast needs a local contrast gain above 1 (at most 10), got '" + text + "'");
    return value;
}

std::optional<std::vector<StrengthChoice>> chooseStrengths(GraphRunner& runner, RenderSetup& setup, uint32_t frames,
                                                           const std::function<bool()>& stopRequested) {
    std::vector<Search> searches;
    // The trials read the unwarped image and each technique's linear one; what renders after
    // them needs only the graph's own outputs (a plain render: no unwarped pass).
    const std::vector<SlotRef> outputs = setup.nodes.outputs();
    std::vector<std::string> slots{"unwarped.color"};
    for (const Technique* technique : setup.autoStrengths) {
        Search& search = searches.emplace_back();
        search.technique = technique;
        search.target = setup.nodes.node(technique->strengthNode).param<double>("target_contrast");
        search.largest = paramBound(setup, *technique, true);
        const double first = technique->firstStrength > 0.0 ? technique->firstStrength : paramBound(setup, *technique, false);
        search.strength = std::max(first, 1e-3 * search.largest);
        search.below = search.best = {technique, search.target, 0.0, 1.0, 1.0, false, 0};
        search.belowExcess = excess(1.0, 1.0, search.target, setup.compensateLuminance);
        slots.push_back(technique->linear);
    }
    const auto searching = [](const Search& s) { return !s.chosen; };
    while (std::any_of(searches.begin(), searches.end(), searching)) {
        for (const Search& search : searches)
            if (searching(search) && setStrength(setup, *search.technique, search.strength)) runner.invalidate();
        // Every trial from the same first frame, afresh: the same random numbers at every strength.
        ++setup.inputs.accumulationEpoch;
        const RenderResult trial = runner.render(frames, slots, stopRequested);
        if (trial.interrupted) return std::nullopt;
        const ImageRGBA32F& unwarped = trial.images.at("unwarped.color");
        for (Search& search : searches) {
            if (!searching(search)) continue;
            const ImageComparison measures =
                compareImages(trial.images.at(search.technique->linear), unwarped, std::span(&kContrastRadius, 1));
            advance(search, measures.contrast.front().ratio, measures.luminanceRatio, search.target, setup.compensateLuminance);
        }
    }
    std::vector<StrengthChoice> choices;
    for (const Search& search : searches) {
        setStrength(setup, *search.technique, search.chosen->strength);
        choices.push_back(*search.chosen);
        choices.back().renders = search.trials;
        if (setup.compensateLuminance && choices.back().luminanceRatio > 0.0) {
            // The panel's ToneMap offsets the unwarped EV it takes (a push constant: no rebuild).
            choices.back().compensationEv = -std::log2(choices.back().luminanceRatio);
            setup.nodes.node(SlotRef::parse(search.technique->display, "technique panel").node)
                .setParam("exposure", choices.back().compensationEv);
        }
    }
    setup.nodes.clearOutputs();
    for (const SlotRef& output : outputs) setup.nodes.addOutput(output.text());
    runner.invalidate();
    ++setup.inputs.accumulationEpoch;
    return choices;
}

MatchedRender renderMatched(RenderSetup& setup, uint32_t frames, const std::vector<std::string>& slots) {
    GraphRunner runner(setup);
    runner.prepare(slots);
    stopAtFrameBoundaries();  // a signal before this ends the process at once: nothing to keep yet
    MatchedRender render;
    if (!setup.autoStrengths.empty()) {
        render.choices = chooseStrengths(runner, setup, frames, interruptRequested);
        if (!render.choices) {
            render.result.interrupted = true;
            return render;
        }
    }
    render.result = runner.render(frames, slots, interruptRequested);
    return render;
}

nlohmann::ordered_json toJson(std::span<const StrengthChoice> choices, double targetContrast) {
    nlohmann::ordered_json techniquesJson = nlohmann::ordered_json::object();
    for (const StrengthChoice& choice : choices) {
        nlohmann::ordered_json params = nlohmann::ordered_json::array();
        for (const char* param : choice.technique->strengthParams)
            if (param) params.push_back(std::string(choice.technique->strengthNode) + "." + param);
        techniquesJson[choice.technique->name] = {{"params", params},
                                                  {"target_contrast", choice.target},
                                                  {"strength", choice.strength},
                                                  {"contrast_ratio", choice.gain},
                                                  {"luminance_ratio", choice.luminanceRatio},
                                                  {"reached", choice.reached},
                                                  {"trial_renders", choice.renders},
                                                  {"compensation_ev", choice.compensationEv}};
    }
    return {{"target_contrast", targetContrast}, {"radius", kContrastRadius}, {"techniques", techniquesJson}};
}

std::string strengthText(const StrengthChoice& choice) {
    char buffer[64];
    std::snprintf(buffer, sizeof buffer, "%.3f%s", choice.strength, choice.reached ? "" : " (target not reached)");
    return buffer;
}

std::string choicesText(std::span<const StrengthChoice> choices) {
    std::string text;
    char buffer[200], compensation[48] = "";
    for (const StrengthChoice& choice : choices) {
        if (choice.compensationEv != 0.0)
            std::snprintf(compensation, sizeof compensation, ", compensated %+.3f EV", choice.compensationEv);
        std::snprintf(buffer, sizeof buffer, "%s%s %s %.3f (r5 x%.3f, luminance x%.3f%s%s)", text.empty() ? "" : ", ",
                      choice.technique->name, "strength", choice.strength, choice.gain, choice.luminanceRatio,
                      choice.compensationEv != 0.0 ? compensation : "", choice.reached ? "" : ", target not reached");
        text += buffer;
    }
    return "auto " + text;
}

}  // namespace lw::cli
