// `lightwarp profile`: the seed's timing study (cost of the analysis against diffusion
// passes, of the warping against light directions) on this device, with the baselines
// measured in the same run, line fits, a copy floor, plots and an HTML page.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>

#include "commands.hpp"
#include "default_graph.hpp"
#include "interrupt.hpp"
#include "lightwarp/atomic_file.hpp"
#include "lightwarp/error.hpp"
#include "lightwarp/frame_loop.hpp"
#include "output_paths.hpp"
#include "render_setup.hpp"
#include "sweep_report.hpp"

namespace lw::cli {
namespace {

// Device memory per pixel the default graph should fit in (issue 25 item 4: 7680x4320 untiled
// on a 2 GiB heap).
constexpr double kGraphBytesPerPixelGoal = 40;

namespace fs = std::filesystem;

constexpr const char* kHelp =
    "usage: lightwarp profile --sweep passes|scale|lights|env_samples|resolution|triangles --out DIR\n"
    "                         [--range FROM:TO:STEP] [--frames N] [--warmup N] [--max-diffusion-passes K]\n"
    "  STEP may be xK for geometric steps (1:32:x2 is 1, 2, 4, ..., 32); resolution values are megapixels,\n"
    "  triangles values millions of triangles (the built-in bumpy model tessellated to that many).\n"
    "  DIR receives report.json, report.csv, trace.json, cost.svg, fps_loss.svg and index.html.\n"
    "  SIGINT/SIGTERM stops at the next frame: report.json and report.csv of the points measured so far\n"
    "  (\"interrupted\": true), exit 128+signal. --validation: under the Khronos validation layer.\n";

struct SeriesPlan {
    std::string name;
    std::string output;                                       // graph output the series renders
    std::function<void(NodeGraph&, double value)> configure;  // sets the swept parameter
    std::function<bool(double value)> applies = [](double) { return true; };
};

struct SweepPlan {
    std::string valueLabel, baseline, defaultRange;
    std::vector<SeriesPlan> series;
};

std::vector<double> parseRange(const std::string& text) {
    const size_t a = text.find(':'), b = text.find(':', a == std::string::npos ? a : a + 1);
    auto fail = [&]() -> std::vector<double> { throw Error("--range needs FROM:TO:STEP (STEP may be xK), got '" + text + "'"); };
    if (a == std::string::npos || b == std::string::npos) return fail();
    auto parse = [&](const std::string& part) {
        char* end = nullptr;
        const double value = std::strtod(part.c_str(), &end);
        if (part.empty() || *end != '\0' || !std::isfinite(value)) fail();
        return value;
    };
    const double from = parse(text.substr(0, a)), to = parse(text.substr(a + 1, b - a - 1));
    std::string step = text.substr(b + 1);
    const bool geometric = !step.empty() && step[0] == 'x';
    const double stepValue = parse(geometric ? step.substr(1) : step);
    if (to < from || (geometric ? stepValue <= 1 || from <= 0 : stepValue <= 0)) return fail();
    std::vector<double> values;
    for (double v = from; v <= to * (1 + 1e-9) && values.size() < 1000; v = geometric ? v * stepValue : v + stepValue)
        values.push_back(v);
    return values;
}

// N white directional lights spread over the upper hemisphere, with a fixed total power.
nlohmann::json lightList(int count) {
    nlohmann::json lights = nlohmann::json::array();
    const double golden = M_PI * (3.0 - std::sqrt(5.0));
    for (int i = 0; i < count; ++i) {
        const double y = 1.0 - (i + 0.5) / count;  // upper hemisphere
        const double r = std::sqrt(1.0 - y * y);
        lights.push_back({{"type", "directional"},
                          {"direction", {r * std::cos(golden * i), y, r * std::sin(golden * i)}},
                          {"color", {1.0, 1.0, 1.0}},
                          {"intensity", 3.0 / count}});
    }
    return lights;
}

SweepPlan planFor(const std::string& sweep, uint32_t maxDiffusionPasses) {
    const std::string warped = DefaultSlots::finalColor, unwarped = DefaultSlots::unwarpedColor;
    auto set = [](NodeGraph& graph, const std::string& target, const nlohmann::json& value) {
        const SlotRef ref = SlotRef::parse(target, "profile");
        graph.node(ref.node).setParam(ref.slot, value);
    };
    auto noChange = [](NodeGraph&, double) {};
    if (sweep == "passes")
        return {"diffusion passes",
                "baseline",
                "0:20:2",
                {{"diffusion", warped,
                  [=](NodeGraph& g, double v) {
                      set(g, "shape.method", "diffusion");
                      // 0 passes: the tensor alone (passes = 0 derives from scale, so scale 0).
                      set(g, "shape.scale", v == 0 ? 0.0 : 2.0);
                      set(g, "shape.passes", int(v));
                  }},
                 {"baseline", unwarped, noChange}}};
    if (sweep == "scale")
        return {"analysis scale sigma (px)",
                "baseline",
                "1:32:x2",
                {{"pyramid", warped,
                  [=](NodeGraph& g, double v) {
                      set(g, "shape.method", "pyramid");
                      set(g, "shape.scale", v);
                      set(g, "lighting.scale", v);
                  }},
                 {"diffusion", warped,
                  [=](NodeGraph& g, double v) {
                      set(g, "shape.method", "diffusion");
                      set(g, "shape.scale", v);
                      set(g, "shape.passes", 0);
                      set(g, "lighting.scale", v);
                  },
                  [=](double v) { return std::round(2 * v * v) <= maxDiffusionPasses; }},
                 {"baseline", unwarped, noChange}}};
    if (sweep == "lights")
        return {"delta lights",
                "unwarped",
                "1:32:x2",
                {{"warped", warped,
                  [=](NodeGraph& g, double v) {
                      set(g, "lighting.lights", lightList(int(v)));
                      set(g, "lighting.env_samples", 0);
                  }},
                 {"unwarped", unwarped, [=](NodeGraph& g, double v) {
                      set(g, "unwarped.lights", lightList(int(v)));
                      set(g, "unwarped.env_samples", 0);
                  }}}};
    if (sweep == "env_samples")
        return {"environment samples per pixel",
                "unwarped",
                "1:64:x2",
                {{"warped", warped, [=](NodeGraph& g, double v) { set(g, "lighting.env_samples", int(v)); }},
                 {"unwarped", unwarped, [=](NodeGraph& g, double v) { set(g, "unwarped.env_samples", int(v)); }}}};
    if (sweep == "resolution") return {"megapixels", "", "0.25:8:x2", {{"default", warped, noChange}}};
    if (sweep == "triangles") return {"million triangles", "", "0.25:4:x2", {{"default", warped, noChange}}};
    throw Error("--sweep must be passes, scale, lights, env_samples, resolution or triangles, got '" + sweep + "'");
}

struct Measurement {
    SweepPoint point;
    ProfileCapture capture;
    std::vector<CompiledPass> passes;
};

class Profiler {
public:
    Profiler(RenderSetup& setup, uint32_t frames, uint32_t warmup) : setup_(setup), frames_(frames), warmup_(warmup) {}

    Measurement measure(const NodeGraph& nodes, const std::string& output) {
        throwIfInterrupted();
        const Declared declared = declare(nodes, output, false);  // every pass of every frame is timed
        return run(*declared.graph);
    }

    // Device memory per pixel of the graph as `render` plans it (caching: what cached passes
    // write for others is kept, not aliased), compiled and not run.
    double cachingBytesPerPixel(const NodeGraph& nodes, const std::string& output) {
        const Declared declared = declare(nodes, output, true);
        declared.graph->compile();
        return bytesPerPixel(*declared.graph);
    }

    // A full-resolution rgba16f copy: the cheapest pass a frame can have.
    double copyFloorMs() {
        if (!copyPipeline_) copyPipeline_ = std::make_unique<ComputePipeline>(*setup_.context, *setup_.compiler, "copy.comp");
        Image source(*setup_.context,
                     {setup_.width, setup_.height, VK_FORMAT_R16G16B16A16_SFLOAT,
                      VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT},
                     "copy source");
        std::vector<std::byte> zeros(size_t(setup_.width) * setup_.height * 8);
        uploadImage(*setup_.context, source, zeros, VK_IMAGE_LAYOUT_GENERAL);
        RenderGraph graph(*setup_.context);
        graph.setOutputExtent({setup_.width, setup_.height});
        const ExternalState general{VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT,
                                    VK_ACCESS_2_MEMORY_READ_BIT | VK_ACCESS_2_MEMORY_WRITE_BIT, VK_IMAGE_LAYOUT_GENERAL};
        graph.importImage("source", source, general, general);
        graph.addPass("copy", PassQueue::Compute, [this](PassBuilder& b) {
            const ImageHandle from = b.readImage("source", ResourceUse::StorageRead);
            const ImageHandle to =
                b.createImage("target", {ImageSize::relative(1.0f), VK_FORMAT_R16G16B16A16_SFLOAT}, ResourceUse::StorageWrite);
            return [this, from, to](PassContext& ctx) {
                copyPipeline_->dispatchBytes(ctx.cmd(), ctx.descriptors(),
                                             {ctx.storageImage("source", from), ctx.storageImage("target", to)}, nullptr, 0,
                                             ctx.outputExtent().width, ctx.outputExtent().height, 1);
            };
        });
        graph.markOutput("target");
        return run(graph).point.passes.front().stats.median;
    }

private:
    // `nodes` with `output` as its only output, declared at the setup's resolution; the graph's
    // passes use the nodes, so it goes first.
    struct Declared {
        NodeGraph nodes;
        std::unique_ptr<RenderGraph> graph;
    };
    Declared declare(const NodeGraph& nodes, const std::string& output, bool caching) {
        Declared declared{NodeGraph::fromJson(nodes.toJson(), "profile graph"), std::make_unique<RenderGraph>(*setup_.context)};
        declared.nodes.clearOutputs();
        declared.nodes.addOutput(output);
        declared.graph->setCaching(caching);
        declared.graph->setOutputExtent({setup_.width, setup_.height});
        declared.nodes.build(*declared.graph, *setup_.context, *setup_.compiler, setup_.inputs);
        return declared;
    }

    double bytesPerPixel(const RenderGraph& graph) const {
        return double(graph.statistics().allocatedBytes) / (double(setup_.width) * setup_.height);
    }

    // Throws Interrupted, with nothing in flight, when a signal arrives.
    Measurement run(RenderGraph& graph) {
        throwIfInterrupted();
        FrameLoop loop(*setup_.context);
        graph.compile();
        stopAtFrameBoundaries();  // and keep what is measured from here on
        for (uint32_t i = 0; i < warmup_ && !interruptRequested(); ++i) loop.renderFrame(graph);
        loop.finish();
        loop.profiler().clearFrames();
        for (uint32_t i = 0; i < frames_ && !interruptRequested(); ++i) loop.renderFrame(graph);
        loop.finish();
        throwIfInterrupted();
        Measurement result;
        result.capture = loop.profiler().capture();
        result.capture.width = setup_.width;
        result.capture.height = setup_.height;
        result.passes = graph.orderedPasses();
        result.point.graphBytesPerPixel = bytesPerPixel(graph);
        if (result.capture.frames.empty()) throw Error("the device reports no timestamps: nothing to profile");
        std::vector<double> totals;
        for (const FrameTiming& frame : result.capture.frames) totals.push_back(frame.frameGpuMs);
        result.point.frame = summarize(totals);
        for (size_t p = 0; p < result.capture.passNames.size(); ++p) {
            std::vector<double> times;
            for (const FrameTiming& frame : result.capture.frames) times.push_back(frame.passGpuMs[p]);
            result.point.passes.push_back({result.capture.passNames[p], summarize(times)});
        }
        return result;
    }

    RenderSetup& setup_;
    uint32_t frames_, warmup_;
    std::unique_ptr<ComputePipeline> copyPipeline_;
};

// Sum of the medians of the passes of one node ("shape" covers "shape/diffuse3"...).
double groupMs(const SweepPoint& point, const std::string& group) {
    double sum = 0;
    for (const PassTiming& pass : point.passes)
        if (pass.name == group || pass.name.rfind(group + "/", 0) == 0) sum += pass.stats.median;
    return sum;
}

const SweepSeries* findSeries(const SweepReport& report, const std::string& name) {
    for (const SweepSeries& s : report.series)
        if (s.name == name && !s.points.empty()) return &s;
    return nullptr;
}

std::string format(const char* pattern, double a, double b = 0, double c = 0) {
    char text[160];
    std::snprintf(text, sizeof text, pattern, a, b, c);
    return text;
}

void addTargets(SweepReport& report) {
    if (report.sweep == "scale") {
        if (const SweepSeries* pyramid = findSeries(report, "pyramid"); pyramid && pyramid->points.size() >= 2) {
            const double first = groupMs(pyramid->points.front(), "shape"), last = groupMs(pyramid->points.back(), "shape");
            report.targets.push_back({format("pyramid analysis at sigma %g costs at most 1.5x its cost at sigma %g",
                                             pyramid->points.back().value, pyramid->points.front().value),
                                      format("%.3f ms vs %.3f ms (%.2fx)", last, first, last / first), last <= 1.5 * first});
        }
        const SweepSeries* pyramid = findSeries(report, "pyramid");
        const SweepSeries* diffusion = findSeries(report, "diffusion");
        if (pyramid && diffusion) {
            // The largest sigma both methods measured: the speed-up the pyramid buys.
            const SweepPoint& d = diffusion->points.back();
            for (const SweepPoint& p : pyramid->points)
                if (p.value == d.value)
                    report.targets.push_back({format("pyramid faster than diffusion at sigma %g (%g passes)", d.value,
                                                     std::round(2 * d.value * d.value)),
                                              format("%.3f ms vs %.3f ms (%.1fx faster)", groupMs(p, "shape"),
                                                     groupMs(d, "shape"), groupMs(d, "shape") / groupMs(p, "shape")),
                                              groupMs(p, "shape") < groupMs(d, "shape")});
        }
    }
    if (report.sweep == "passes") {
        if (const SweepSeries* diffusion = findSeries(report, "diffusion"); diffusion && diffusion->points.size() >= 2) {
            std::vector<double> x, y;
            for (const SweepPoint& p : diffusion->points) x.push_back(p.value), y.push_back(groupMs(p, "shape"));
            const LineFit fit = fitLine(x, y);
            report.targets.push_back({"diffusion analysis cost linear in passes (r2 >= 0.98)",
                                      format("%.3f ms + %.3f ms per pass, r2 = %.4f", fit.intercept, fit.slope, fit.r2),
                                      fit.r2 >= 0.98});
        }
    }
    if (report.sweep == "lights" || report.sweep == "env_samples") {
        // The lighting node's own cost: the frame total also carries the G-buffer, whose
        // noise on a shared machine is larger than the effect measured here.
        const SweepSeries* warped = findSeries(report, "warped");
        const SweepSeries* unwarped = findSeries(report, "unwarped");
        auto nodeFit = [](const SweepSeries& series, const std::string& node) {
            std::vector<double> x, y;
            for (const SweepPoint& p : series.points) x.push_back(p.value), y.push_back(groupMs(p, node));
            return fitLine(x, y);
        };
        if (warped && unwarped && warped->points.size() >= 2 && unwarped->points.size() >= 2) {
            const LineFit w = nodeFit(*warped, "lighting"), u = nodeFit(*unwarped, "unwarped");
            const char* unit = report.sweep == "lights" ? "light" : "sample";
            report.targets.push_back(
                {std::string("warped per-") + unit + " slope at most 1.3x the unwarped slope (lighting pass)",
                 format("%.4f vs %.4f ms (%.2fx)", w.slope, u.slope, w.slope / u.slope) + " per " + unit +
                     (u.slope > 0 ? "" : "; unwarped slope not positive: noise dominates"),
                 u.slope > 0 && w.slope <= 1.3 * u.slope});
            // A cliff: one step costing far more than the fit predicts (an unrolled loop).
            double worst = 0;
            for (const SweepPoint& p : warped->points)
                worst = std::max(worst, groupMs(p, "lighting") / (w.intercept + w.slope * p.value));
            report.targets.push_back({"no cliff: every warped lighting-pass time within 1.5x of its fitted line",
                                      format("worst %.2fx", worst), worst <= 1.5});
        }
    }
    if ((report.sweep == "resolution" || report.sweep == "triangles") && !report.series.empty()) {
        const bool triangles = report.sweep == "triangles";
        std::map<std::string, std::pair<std::vector<double>, std::vector<double>>> groups;
        for (const SweepPoint& p : report.series.front().points)
            for (const PassTiming& pass : p.passes) {
                const std::string group = pass.name.substr(0, pass.name.find('/'));
                auto& [x, y] = groups[group];
                if (x.empty() || x.back() != p.value) x.push_back(p.value), y.push_back(0);
                y.back() += pass.stats.median;
            }
        std::vector<SweepSeries> perGroup;
        for (const auto& [group, xy] : groups) {
            SweepSeries s{group, {}};
            for (size_t i = 0; i < xy.first.size(); ++i) {
                SweepPoint point;
                point.value = xy.first[i];
                point.frame = {xy.second[i], xy.second[i], xy.second[i], xy.second[i], 1};
                s.points.push_back(point);
            }
            // Over triangles only the G-buffer draws them: the other passes are per pixel.
            if (auto fit = s.fit(); fit && (!triangles || group == "gbuffer"))
                report.targets.push_back(
                    {"pass '" + group + "' linear in " + (triangles ? "triangle" : "pixel") + " count (r2 >= 0.99)",
                     format(triangles ? "%.3f ms + %.3f ms per million triangles, r2 = %.4f"
                                      : "%.3f ms + %.3f ms per megapixel, r2 = %.4f",
                            fit->intercept, fit->slope, fit->r2),
                     fit->r2 >= 0.99});
            perGroup.push_back(std::move(s));
        }
        report.series = std::move(perGroup);
    }
}

}  // namespace

int runProfile(const Arguments& args) {
    std::set<std::string> valueOptions = sceneValueOptions();
    valueOptions.insert({"--sweep", "--range", "--frames", "--warmup", "--out", "--max-diffusion-passes"});
    std::set<std::string> flags = sceneFlags();
    flags.insert({"--help", "--validation"});
    OptionReader options("profile", args, valueOptions, flags);
    if (options.flag("--help")) {
        std::printf("%s%s", kHelp, sceneOptionsHelp);
        return 0;
    }
    const auto sweep = options.value("--sweep");
    const auto outDir = options.value("--out");
    if (!sweep) throw Error("--sweep is required (passes, scale, lights, env_samples, resolution, triangles)");
    if (!outDir) throw Error("--out DIR is required");
    const SweepPlan plan = planFor(*sweep, options.positiveInt("--max-diffusion-passes", 64));
    const std::vector<double> values = parseRange(options.value("--range", plan.defaultRange));
    const uint32_t frames = options.positiveInt("--frames", 30);
    const uint32_t warmup = options.value("--warmup") == std::optional<std::string>("0") ? 0 : options.positiveInt("--warmup", 5);
    requireWritableFolder("--out", *outDir);

    RenderSetup setup = RenderSetup::fromOptions(options, options.flag("--validation"));
    const uint32_t baseWidth = setup.width, baseHeight = setup.height;
    Profiler profiler(setup, frames, warmup);

    SweepReport report;
    report.device = {setup.context->properties().deviceName, setup.context->driverName(),
                     versionString(setup.context->properties().apiVersion), setup.context->timestampPeriodNs()};
    report.width = baseWidth;
    report.height = baseHeight;
    report.sweep = *sweep;
    report.valueLabel = plan.valueLabel;
    report.frames = frames;
    report.warmup = warmup;
    report.model = setup.modelName;
    report.paperNotes = {"paper (GeForce 8800 GTX, 800x600): shape analysis 0.7 ms + 0.4 ms per diffusion pass",
                         "paper (GeForce 8800 GTX, 800x600): light warping 0.5 ms per light direction, no fixed overhead",
                         "paper: warping roughly halves the frame rate of its direct-lighting renderer at 800x600"};
    for (const SeriesPlan& s : plan.series) report.series.push_back({s.name, {}});

    const auto start = std::chrono::steady_clock::now();
    size_t done = 0;
    const size_t total = values.size() * plan.series.size() + 2;
    auto progress = [&](const std::string& what) {
        ++done;
        const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        std::fprintf(stderr, "lightwarp profile: [%zu/%zu] %s, %.1f s elapsed, ~%.0f s left\n", done, total, what.c_str(),
                     elapsed, elapsed / done * (total - done));
    };

    stopOnInterrupt();
    ProfileCapture lastCapture;
    try {
        report.copyFloorMs = profiler.copyFloorMs();
        progress("copy floor " + format("%.3f ms", report.copyFloorMs));
        {
            const Measurement defaults = profiler.measure(setup.nodes, DefaultSlots::finalColor);
            uint32_t fullResolution = 0;
            for (const CompiledPass& pass : defaults.passes)
                fullResolution += pass.largestWrittenPixels == uint64_t(baseWidth) * baseHeight ? 1 : 0;
            const double bound = 4.0 * fullResolution * report.copyFloorMs;
            report.targets.push_back(
                {format("default graph within 4x the copy floors of its %g full-resolution passes", fullResolution),
                 format("%.2f ms vs %.2f ms (%.2f floors)", defaults.point.frame.median, bound,
                        defaults.point.frame.median / report.copyFloorMs),
                 defaults.point.frame.median <= bound});
            progress("default graph " + format("%.2f ms", defaults.point.frame.median));
            // Issue 25's memory goal, for the graph `render` runs (caching) at the base resolution.
            const double cached = profiler.cachingBytesPerPixel(setup.nodes, DefaultSlots::finalColor);
            report.targets.push_back(
                {format("default graph within %g bytes of device memory per pixel (caching, as render plans it)",
                        kGraphBytesPerPixelGoal),
                 format("%.1f bytes per pixel (%.1f without caching)", cached, defaults.point.graphBytesPerPixel.value_or(0.0)),
                 cached <= kGraphBytesPerPixelGoal});
        }

        for (double value : values) {
            if (*sweep == "triangles") {
                // The bumpy model at `value` million triangles, framed as --model would be.
                const Scene model = makeBumpyModel(uint64_t(value * 1e6));
                size_t count = 0;
                for (const Mesh& mesh : model.meshes) count += mesh.indices.size() / 3;
                setup.setModel(model, "bumpy");
                value = double(count) / 1e6;
            }
            if (*sweep == "resolution") {
                // value megapixels at the chosen aspect ratio
                const double aspect = double(baseWidth) / baseHeight;
                setup.width = std::max(8u, uint32_t(std::lround(std::sqrt(value * 1e6 * aspect))));
                setup.height = std::max(8u, uint32_t(std::lround(setup.width / aspect)));
                value = setup.width * double(setup.height) / 1e6;
            }
            for (size_t s = 0; s < plan.series.size(); ++s) {
                const SeriesPlan& series = plan.series[s];
                if (!series.applies(value)) {
                    progress(series.name + " skipped at " + format("%g", value));
                    continue;
                }
                NodeGraph nodes = NodeGraph::fromJson(setup.nodes.toJson(), "profile graph");
                series.configure(nodes, value);
                Measurement measurement = profiler.measure(nodes, series.output);
                measurement.point.value = value;
                report.series[s].points.push_back(measurement.point);
                lastCapture = std::move(measurement.capture);
                progress(series.name + " at " + format("%g", value) + ": " +
                         format("%.2f ms", report.series[s].points.back().frame.median));
            }
        }
    } catch (const Interrupted&) {
        report.interrupted = true;
    }
    setup.width = baseWidth;
    setup.height = baseHeight;

    const fs::path dir = *outDir;
    if (report.interrupted) {
        // The points measured so far, without targets or plots (they would judge a partial sweep).
        writeFileAtomically(dir / "report.json", report.toJson().dump(2) + "\n");
        writeFileAtomically(dir / "report.csv", report.toCsv());
        std::fprintf(stderr, "lightwarp profile: interrupted by %s after %zu of %zu measurements: wrote %s and %s\n",
                     interruptSignalName().c_str(), done, total, (dir / "report.json").string().c_str(),
                     (dir / "report.csv").string().c_str());
        return interruptExitCode();
    }
    addTargets(report);
    writeFileAtomically(dir / "report.json", report.toJson().dump(2) + "\n");
    writeFileAtomically(dir / "report.csv", report.toCsv());
    writeFileAtomically(dir / "trace.json", toChromeTrace(lastCapture).dump() + "\n");
    report.writePlotsAndPage(dir, plan.baseline);

    for (const SweepSeries& s : report.series)
        if (auto fit = s.fit())
            std::printf("%s: %.4f ms per unit + %.3f ms, r2 %.4f\n", s.name.c_str(), fit->slope, fit->intercept, fit->r2);
    for (const SweepTarget& target : report.targets)
        std::printf("%s %s: %s\n", target.met ? "[met]    " : "[missed] ", target.description.c_str(), target.measured.c_str());
    for (const std::string& note : report.paperNotes) std::printf("%s\n", note.c_str());
    std::printf("wrote %s\n", (dir / "index.html").string().c_str());
    return 0;
}

}  // namespace lw::cli
