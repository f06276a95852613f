// `lightwarp soak`: a long run of one graph, checking that it leaks nothing and drifts
// nowhere: host heap and device memory, and the image, after K frames and after N frames.
#include <malloc.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>

#include "commands.hpp"
#include "interrupt.hpp"
#include "lightwarp/error.hpp"
#include "lightwarp/frame_loop.hpp"
#include "lightwarp/profile_report.hpp"
#include "lightwarp/readback.hpp"
#include "output_paths.hpp"
#include "render_setup.hpp"

namespace lw::cli {
namespace {

constexpr const char* kHelp =
    "usage: lightwarp soak [--frames N] [--check-at K] [--report FILE.json] [--validation] [scene options]\n"
    "  Renders N frames (default 10000) of the graph (default: the built-in one, at 160x120) with\n"
    "  progressive accumulation off and the frame number held at 0, so every frame is the same\n"
    "  estimate. After frame K (default 100) and after frame N it waits for the GPU, reads the\n"
    "  final image back and samples the host heap in use (malloc's, every thread's arena: the\n"
    "  lowest over the 20 frames up to that point, since the driver allocates in bursts) and\n"
    "  the device memory (the engine's allocations; VK_EXT_memory_budget's heap usage where the\n"
    "  device has it). Fails (exit 1) when either memory grew by 1 % or more, or the two images\n"
    "  differ in any bit. The resident set (VmRSS) is reported, not judged: the kernel pages\n"
    "  shared libraries in and out under load, which moves it by megabytes.\n";

// Frames over which the host heap's floor is taken: lavapipe's queue thread allocates and
// frees up to ~12 MiB in bursts of a few frames (heaptrack), so one reading can be 15 % high
// while the floor stays within 0.1 %. A leak raises the floor.
constexpr uint32_t kHeapWindow = 20;

struct Sample {
    uint32_t frame = 0;
    uint64_t heapBytes = 0;  // malloc'd and in use, mmap'd chunks included: the window's floor
    uint64_t residentBytes = 0;
    uint64_t engineDeviceBytes = 0;
    uint64_t heapUsageBytes = 0;  // VK_EXT_memory_budget, summed over heaps; 0 without it
    ImageRGBA32F image;
};

uint64_t residentBytes() {
    std::ifstream status("/proc/self/status");
    for (std::string line; std::getline(status, line);)
        if (line.rfind("VmRSS:", 0) == 0) return std::stoull(line.substr(6)) * 1024;  // "VmRSS:   1234 kB"
    throw Error("cannot read VmRSS from /proc/self/status");
}

uint64_t heapBytesInUse() {
    const struct mallinfo2 heap = mallinfo2();
    return heap.uordblks + heap.hblkhd;
}

double growthPercent(uint64_t from, uint64_t to) { return from == 0 ? 0.0 : 100.0 * (double(to) - double(from)) / double(from); }

nlohmann::ordered_json memoryJson(uint64_t first, uint64_t last) {
    return {{"at_check_bytes", first}, {"at_end_bytes", last}, {"growth_percent", growthPercent(first, last)}};
}

}  // namespace

int runSoak(const Arguments& args) {
    std::set<std::string> valueOptions = sceneValueOptions();
    valueOptions.insert({"--frames", "--check-at", "--report"});
    std::set<std::string> flags = sceneFlags();
    flags.insert({"--help", "--validation"});
    OptionReader options("soak", args, valueOptions, flags);
    if (options.flag("--help")) {
        std::printf("%s%s", kHelp, sceneOptionsHelp);
        return 0;
    }
    const uint32_t frames = options.positiveInt("--frames", 10000);
    const uint32_t checkAt = options.positiveInt("--check-at", 100);
    if (checkAt >= frames) throw Error("--check-at must be below --frames");
    const auto report = options.value("--report");
    if (report) requireWritableFile("--report", *report);

    Arguments sceneArgs = args;  // the soak's default resolution, unless given
    if (!options.value("--width")) sceneArgs.insert(sceneArgs.end(), {"--width", "160"});
    if (!options.value("--height")) sceneArgs.insert(sceneArgs.end(), {"--height", "120"});
    RenderSetup setup =
        RenderSetup::fromOptions(OptionReader("soak", sceneArgs, valueOptions, flags), options.flag("--validation"));
    for (const auto& node : setup.nodes.nodes())
        if (node->params().contains("accumulate")) node->setParam("accumulate", false);
    const std::string slot = setup.nodes.outputs().front().text();
    const Context& context = *setup.context;

    RenderGraph graph(*setup.context);
    setup.build(graph);
    FrameLoop loop(context);
    uint64_t heapFloor = UINT64_MAX;
    auto sample = [&](uint32_t frame) {
        loop.finish();
        Sample s;
        s.frame = frame;
        s.image = readImageRGBA32F(context, graph.image(slot), graph.finalLayout(slot));
        s.heapBytes = std::min(heapFloor, heapBytesInUse());
        heapFloor = UINT64_MAX;
        s.residentBytes = residentBytes();
        s.engineDeviceBytes = context.engineDeviceMemory();
        for (const HeapUsage& heap : context.memoryHeaps()) s.heapUsageBytes += heap.usage;
        return s;
    };

    stopOnInterrupt();
    stopAtFrameBoundaries();
    const auto start = std::chrono::steady_clock::now();
    Sample atCheck;
    uint32_t frame = 0;
    while (frame < frames && !interruptRequested()) {
        setup.inputs.frameNumber = 0;  // the same seed every frame
        loop.renderFrame(graph);
        ++frame;
        const bool beforeCheck = frame + kHeapWindow > checkAt && frame <= checkAt;
        if (beforeCheck || frame + kHeapWindow > frames) heapFloor = std::min(heapFloor, heapBytesInUse());
        // Timings are not what the soak measures; the profiler would keep every frame's.
        if (frame % 100 == 0) loop.profiler().clearFrames();
        if (frame == checkAt) atCheck = sample(frame);
        if (frame % 1000 == 0) std::fprintf(stderr, "lightwarp soak: %u of %u frames\n", frame, frames);
    }
    if (frame < frames) {
        loop.finish();
        std::fprintf(stderr, "lightwarp soak: interrupted by %s after %u of %u frames\n", interruptSignalName().c_str(), frame,
                     frames);
        return interruptExitCode();
    }
    const Sample atEnd = sample(frame);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (context.validationEnabled() && context.validationMessageCount() > 0)
        throw Error(std::to_string(context.validationMessageCount()) +
                    " validation messages; first: " + context.validationMessages().front());

    size_t differing = 0;
    for (size_t i = 0; i < atEnd.image.texels.size(); i += 4)
        differing += std::memcmp(&atEnd.image.texels[i], &atCheck.image.texels[i], 4 * sizeof(float)) != 0;
    const double heapGrowth = growthPercent(atCheck.heapBytes, atEnd.heapBytes);
    const double residentGrowth = growthPercent(atCheck.residentBytes, atEnd.residentBytes);
    const double deviceGrowth = growthPercent(atCheck.engineDeviceBytes, atEnd.engineDeviceBytes);
    const double usageGrowth = growthPercent(atCheck.heapUsageBytes, atEnd.heapUsageBytes);
    const bool passed = differing == 0 && heapGrowth < 1.0 && deviceGrowth < 1.0 && usageGrowth < 1.0;

    if (report) {
        nlohmann::ordered_json json;
        json["device"] = context.properties().deviceName;
        json["resolution"] = {setup.width, setup.height};
        json["frames"] = frames;
        json["check_at"] = checkAt;
        json["seconds"] = seconds;
        json["host_heap"] = memoryJson(atCheck.heapBytes, atEnd.heapBytes);
        json["resident_memory"] = memoryJson(atCheck.residentBytes, atEnd.residentBytes);
        json["engine_device_memory"] = memoryJson(atCheck.engineDeviceBytes, atEnd.engineDeviceBytes);
        json["heap_usage"] = context.memoryBudgetSupported() ? memoryJson(atCheck.heapUsageBytes, atEnd.heapUsageBytes)
                                                             : nlohmann::ordered_json(nullptr);
        json["differing_pixels"] = differing;
        json["identical"] = differing == 0;
        json["passed"] = passed;
        writeJsonAtomically(*report, json);
    }
    std::printf(
        "%u frames at %ux%u in %.1f s; after frame %u / %u: host heap %.2f / %.2f MiB (%+.3f %%), resident %.2f / %.2f "
        "MiB (%+.3f %%, not judged), engine device memory "
        "%.2f / %.2f MiB (%+.3f %%), heap usage %s; images %s\n",
        frames, setup.width, setup.height, seconds, checkAt, frames, atCheck.heapBytes / 1048576.0, atEnd.heapBytes / 1048576.0,
        heapGrowth, atCheck.residentBytes / 1048576.0, atEnd.residentBytes / 1048576.0, residentGrowth,
        atCheck.engineDeviceBytes / 1048576.0, atEnd.engineDeviceBytes / 1048576.0, deviceGrowth,
        context.memoryBudgetSupported()
            ? (std::to_string(atCheck.heapUsageBytes >> 10) + " / " + std::to_string(atEnd.heapUsageBytes >> 10) + " KiB").c_str()
            : "not reported (no VK_EXT_memory_budget)",
        differing == 0 ? "bit-identical" : (std::to_string(differing) + " pixels differ").c_str());
    if (!passed)
        throw Error("soak failed: host heap or device memory grew by 1 % or more, or the images differ (see the line above)");
    return 0;
}

}  // namespace lw::cli
