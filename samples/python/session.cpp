#include "session.hpp"

#include "comparison.hpp"
#include "default_graph.hpp"
#include "lightwarp/error.hpp"
#include "lightwarp/gpu_scene.hpp"
#include "matched_strength.hpp"
#include "options.hpp"
#include "validation_gate.hpp"

namespace lw::python {

const char* const kRenderCommand = "render";

namespace {

SlotRef parameterName(const std::string& name) {
    const SlotRef ref = SlotRef::parse(name, "parameter");
    if (ref.slot.empty()) throw Error("parameter '" + name + "': name it node.param");
    return ref;
}

}  // namespace

Session::Session(SessionOptions options) : validation_(options.validation) {
    std::set<std::string> valueOptions = cli::sceneValueOptions(), flags = cli::sceneFlags();
    valueOptions.insert({"--techniques", "--target-contrast"});
    flags.insert({"--compare", "--matched", "--compensate-luminance"});
    const cli::OptionReader reader(kRenderCommand, options.arguments, valueOptions, flags);
    validationMessagesBefore_ = cli::validationMessagesSeen();
    options.host.choosesAutoStrengths = true;
    setup_ = std::make_unique<RenderSetup>(RenderSetup::fromOptions(reader, validation_, std::move(options.host)));
    compare_ = !setup_->techniques.empty();
    runner_ = std::make_unique<GraphRunner>(*setup_);
}

Session::~Session() = default;

const RenderSetup& Session::setup() const {
    if (!setup_) throw Error("the session is closed");
    return *setup_;
}

RenderSetup& Session::setup() {
    if (!setup_) throw Error("the session is closed");
    return *setup_;
}

uint64_t Session::sceneId() const { return setup().scene->id(); }

std::optional<RenderOutput> Session::render(uint32_t frames, const std::vector<std::string>& aovs, bool accumulate,
                                            const std::function<bool()>& stopRequested) {
    RenderSetup& current = setup();
    if (frames == 0) throw Error("frames must be at least 1");
    const std::string finalSlot = current.nodes.outputs().front().text();
    std::vector<std::string> slots{finalSlot};
    for (const std::string& name : aovs) slots.push_back(cli::aovSlot(name));
    if (compare_)
        for (const std::string& slot : cli::compareSlots(current.techniques)) slots.push_back(slot);
    std::optional<std::vector<cli::StrengthChoice>> choices;
    if (!accumulate) {
        ++current.inputs.accumulationEpoch;
        nextFrame_ = 0;
        // Auto strengths are chosen afresh for the view; accumulate=True keeps them.
        if (!current.autoStrengths.empty()) {
            choices = cli::chooseStrengths(*runner_, current, frames, stopRequested);
            if (!choices) return std::nullopt;
        }
    }
    cli::RenderResult result = runner_->render(frames, slots, stopRequested, nextFrame_);
    nextFrame_ += result.capture.frames.size();
    ++renders_;
    if (result.interrupted) return std::nullopt;

    RenderOutput output;
    nlohmann::ordered_json report = toJson(result.capture);
    if (compare_) {
        cli::Comparison comparison = cli::makeComparison(result.images, current.techniques);
        output.image = std::move(comparison.picture);
        report["compare"] = cli::toJson(comparison.measures);
        output.compareJson = report["compare"].dump();
    } else {
        output.image = result.images.at(finalSlot);
    }
    for (const std::string& name : aovs) output.aovs.emplace(name, result.images.at(cli::aovSlot(name)));
    if (choices) report["matched"] = cli::toJson(*choices, current.targetContrast);
    output.reportJson = report.dump();
    return output;
}

void Session::set(const std::string& name, const nlohmann::json& value) {
    const SlotRef ref = parameterName(name);
    RenderSetup& current = setup();
    if (current.setParamOrAuto(ref.node, ref.slot, value)) runner_->invalidate();
}

nlohmann::json Session::get(const std::string& name) const {
    const SlotRef ref = parameterName(name);
    const nlohmann::json& params = setup().nodes.node(ref.node).params();
    if (!params.contains(ref.slot)) throw Error("node '" + ref.node + "' has no parameter '" + ref.slot + "'");
    return params.at(ref.slot);
}

void Session::close() {
    if (!setup_) return;
    runner_.reset();
    setup_.reset();
    // Messages of the device's destruction (objects leaked) come only now.
    const uint32_t messages = cli::validationMessagesSeen() - validationMessagesBefore_;
    if (validation_ && messages > 0)
        throw Error(std::to_string(messages) + " validation messages; first: " + cli::firstValidationMessage());
}

}  // namespace lw::python
