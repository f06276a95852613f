// `lightwarp render`: one model, headless, to an image with its GPU timing report.
#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>

#include "commands.hpp"
#include "comparison.hpp"
#include "default_graph.hpp"
#include "interrupt.hpp"
#include "lightwarp/error.hpp"
#include "lightwarp/image_io.hpp"
#include "lightwarp/profile_report.hpp"
#include "lightwarp/timing_stats.hpp"
#include "matched_strength.hpp"
#include "output_paths.hpp"
#include "render_run.hpp"
#include "render_setup.hpp"
#include "tiled_still.hpp"

namespace lw::cli {
namespace {

namespace fs = std::filesystem;

constexpr const char* kHelp =
    "usage: lightwarp render [options] [--out FILE] [--report FILE.json] [--frames N]\n"
    "                        [--aov NAME=FILE.exr]... [--compare] [--techniques LIST] [--no-cache]\n"
    "                        [--validation] [--bit-depth 8|16] [--tile N [--tile-apron N]]\n"
    "  --out FILE        final image; .png/.jpg get the tone-mapped 8-bit output, .exr the linear\n"
    "                    HDR color (default out/render.png)\n"
    "  --bit-depth 16    a 16-bit .png (for prints): tone mapped on the host, as a still in tiles\n"
    "  --tile N          render in tiles of N x N pixels (16 to 16384) plus an apron each, exposure\n"
    "                    metered over the whole image; a still larger than the device is tiled\n"
    "                    without it (docs/tiling.md); --aov too, but not --compare or --report\n"
    "  --tile-apron N    the apron instead of the graph's footprint (for tests: a small one shows seams)\n"
    "  --aov NAME=FILE   intermediate image as float EXR; NAME is normal, depth, albedo, color\n"
    "                    (linear HDR before tone mapping), curvature, or any node.slot of the graph\n"
    "  --compare         write the techniques' panels side by side, labelled, into --out, and\n"
    "                    measure each against unwarped (local contrast, mean luminance; in the summary\n"
    "                    line and the report's \"compare\" section, keyed by technique, docs/reports.md)\n"
    "  --techniques LIST the panels, comma-separated, in order (default unwarped,warped,curvature;\n"
    "                    implies --compare), all at the unwarped image's exposure (docs/techniques.md):\n";
constexpr const char* kHelpMatched =
    "  --matched         every compared technique at the same enhancement: their strengths auto\n"
    "  --target-contrast G   what an auto strength reaches (--set lighting.strength=auto, --matched): the\n"
    "                    local contrast gain against unwarped at r = 5 (default 1.2), mean luminance kept\n"
    "                    within 5 %; chosen once for the view, reported (\"matched\" section, summary line)\n"
    "  --compensate-luminance  with auto strengths: the target gain alone is sought, and each such panel\n"
    "                    is shown at the unwarped image's mean luminance (its exposure offset by\n"
    "                    -log2 of its luminance ratio, reported as compensation_ev)\n";
constexpr const char* kHelpAfterTechniques =
    "  --report FILE     profiler JSON (per-pass GPU times) for the frames rendered\n"
    "  --frames N        frames to render (default 5); timings are over all of them. SIGINT/SIGTERM\n"
    "                    stops at the next frame: the report of the frames done, no image (exit 128+signal)\n"
    "  --no-cache        run every pass every frame (by default a pass whose inputs did not change\n"
    "                    keeps its outputs: with a still camera the G-buffer and analysis run once)\n"
    "  --validation      run under the Khronos validation layer; any message fails the run\n";

std::string lowerExtension(const fs::path& path) {
    std::string extension = path.extension().string();
    for (char& c : extension) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return extension;
}

void requireExtension(const fs::path& path, std::initializer_list<const char*> allowed, const char* what) {
    const std::string extension = lowerExtension(path);
    for (const char* ok : allowed)
        if (extension == ok) return;
    std::string list;
    for (const char* ok : allowed) list += (list.empty() ? "" : ", ") + std::string(ok);
    throw Error(std::string(what) + " " + path.string() + ": unsupported extension (use " + list + ")");
}

void writeFloatImage(const fs::path& path, const ImageRGBA32F& image) {
    writeImage(path, image.width, image.height, 4, image.texels, ImageEncoding::Float32);
}

std::string summaryLine(const ProfileCapture& capture, const RenderSetup& setup) {
    std::string line = capture.device.name + ", " + std::to_string(setup.width) + "x" + std::to_string(setup.height) + ", " +
                       std::to_string(capture.frames.size()) + " frames, GPU ms (median):";
    char buffer[64];
    for (size_t p = 0; p < capture.passNames.size(); ++p) {
        std::vector<double> times;
        for (const FrameTiming& frame : capture.frames) times.push_back(frame.passGpuMs[p]);
        std::snprintf(buffer, sizeof buffer, " %s %.2f", capture.passNames[p].c_str(), summarize(times).median);
        line += buffer;
    }
    std::vector<double> totals;
    for (const FrameTiming& frame : capture.frames) totals.push_back(frame.frameGpuMs);
    std::snprintf(buffer, sizeof buffer, " | frame %.2f", summarize(totals).median);
    return line + buffer;
}

}  // namespace

int runRender(const Arguments& args) {
    std::set<std::string> valueOptions = sceneValueOptions();
    valueOptions.insert(
        {"--out", "--report", "--frames", "--aov", "--bit-depth", "--tile", "--tile-apron", "--techniques", "--target-contrast"});
    std::set<std::string> flags = sceneFlags();
    flags.insert({"--help", "--compare", "--matched", "--compensate-luminance", "--validation", "--no-cache"});
    OptionReader options("render", args, valueOptions, flags);
    if (options.flag("--help")) {
        std::printf("%s%s%s%s%s", kHelp, techniquesHelp(20).c_str(), kHelpMatched, kHelpAfterTechniques, sceneOptionsHelp);
        return 0;
    }
    const fs::path out = options.value("--out", "out/render.png");
    requireExtension(out, {".png", ".jpg", ".jpeg", ".exr"}, "--out");
    const uint32_t frames = options.positiveInt("--frames", 5);
    std::vector<std::pair<std::string, fs::path>> aovs;
    for (const std::string& request : options.values("--aov")) {
        const size_t equals = request.find('=');
        if (equals == std::string::npos || equals == 0 || equals + 1 == request.size())
            throw Error("--aov needs NAME=FILE.exr, got '" + request + "'");
        const fs::path file = request.substr(equals + 1);
        requireExtension(file, {".exr"}, "--aov");
        aovs.emplace_back(aovSlot(request.substr(0, equals)), file);
    }
    const bool compare = options.flag("--compare") || options.value("--techniques");
    const bool validation = options.flag("--validation");
    const std::optional<std::string> report = options.value("--report");
    StillRequest still{out, lowerExtension(out) == ".exr", options.positiveInt("--bit-depth", 8), frames};
    if (still.pngBits != 8 && still.pngBits != 16)
        throw Error("--bit-depth must be 8 or 16, got " + std::to_string(still.pngBits));
    if (still.pngBits == 16 && lowerExtension(out) != ".png")
        throw Error("--bit-depth 16 needs a .png --out, got " + out.string());
    if (options.value("--tile")) {
        still.tileCore = options.positiveInt("--tile", 0);
        if (*still.tileCore < 16 || *still.tileCore > 16384)
            throw Error("--tile must be 16 to 16384 pixels, got " + std::to_string(*still.tileCore));
    }
    if (const auto apron = options.value("--tile-apron")) {
        if (!still.tileCore) throw Error("--tile-apron needs --tile");
        still.apron = *apron == "0" ? 0 : options.positiveInt("--tile-apron", 0);
    }
    requireWritableFile("--out", out);
    for (const auto& [slot, file] : aovs) requireWritableFile("--aov", file);
    if (report) requireWritableFile("--report", *report);

    RenderSetup setup = RenderSetup::fromOptions(options, validation, HostInputs{.choosesAutoStrengths = true});
    setup.passCache = !options.flag("--no-cache");
    if (still.tileCore || still.pngBits == 16 || needsTiles(setup)) {
        const std::string why = still.tileCore        ? "--tile"
                                : still.pngBits == 16 ? "--bit-depth 16"
                                                      : std::to_string(setup.width) + "x" + std::to_string(setup.height) +
                                                            " does not fit the device untiled";
        if (compare || report || !setup.autoStrengths.empty())
            throw Error(std::string(compare  ? "--compare"
                                    : report ? "--report"
                                             : "an auto strength") +
                        " is not rendered in tiles, and this still is (" + why + ")");
        still.aovs = aovs;
        stopOnInterrupt();
        if (!renderStill(setup, still)) {
            std::fprintf(stderr, "lightwarp render: interrupted by %s: no image\n", interruptSignalName().c_str());
            return interruptExitCode();
        }
        std::printf("wrote %s\n", out.string().c_str());
        return 0;
    }
    // The final image: the graph's first output, or for .exr its linear input color.
    const std::string finalSlot = setup.nodes.outputs().front().text();
    const bool hdrOut = lowerExtension(out) == ".exr" && finalSlot == DefaultSlots::finalColor;
    std::vector<std::string> slots{hdrOut ? DefaultSlots::color : finalSlot};
    for (const auto& [slot, file] : aovs) slots.push_back(slot);
    for (const std::string& slot : compareSlots(setup.techniques)) slots.push_back(slot);

    stopOnInterrupt();
    MatchedRender render = renderMatched(setup, frames, slots);
    const RenderResult& result = render.result;
    const std::optional<std::vector<StrengthChoice>>& choices = render.choices;
    if (result.interrupted) {
        // What was measured is kept; the image is not what was asked for, so none is written.
        std::string kept = "no image";
        if (report && !result.capture.frames.empty()) {
            nlohmann::ordered_json json = toJson(result.capture);
            json["interrupted"] = true;
            writeJsonAtomically(*report, json);
            kept += ", report " + *report;
        }
        std::fprintf(stderr, "lightwarp render: interrupted by %s after %zu of %u frames: %s\n", interruptSignalName().c_str(),
                     result.capture.frames.size(), frames, kept.c_str());
        return interruptExitCode();
    }
    std::optional<Comparison> comparison;
    if (compare) comparison = makeComparison(result.images, setup.techniques);
    const ImageRGBA32F& image = comparison ? comparison->picture : result.images.at(slots.front());
    if (hdrOut)
        writeFloatImage(out, image);
    else
        writeImage(out, image.width, image.height, 4, image.texels);
    for (const auto& [slot, file] : aovs) writeFloatImage(file, result.images.at(slot));

    if (report) {
        nlohmann::ordered_json json = toJson(result.capture);
        if (comparison) json["compare"] = toJson(comparison->measures);
        if (choices) json["matched"] = toJson(*choices, setup.targetContrast);
        writeJsonAtomically(*report, json);
    }
    if (!result.capture.frames.empty())
        std::printf("%s%s%s\n", summaryLine(result.capture, setup).c_str(),
                    comparison && !comparison->measures.empty() ? (" | " + ratiosText(comparison->measures)).c_str() : "",
                    choices ? (" | " + choicesText(*choices)).c_str() : "");
    std::printf("wrote %s\n", out.string().c_str());
    return 0;
}

}  // namespace lw::cli
