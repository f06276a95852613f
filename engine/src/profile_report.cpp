#include "lightwarp/profile_report.hpp"

#include <charconv>
#include <set>

#include "lightwarp/atomic_file.hpp"
#include "lightwarp/error.hpp"
#include "lightwarp/timing_stats.hpp"

namespace lw {
namespace {

void validate(const ProfileCapture& capture) {
    if (capture.frames.empty()) throw Error("profile report: the capture has no frames");
    std::set<std::string> seen;
    for (const std::string& name : capture.passNames)
        if (!seen.insert(name).second) throw Error("profile report: pass name \"" + name + "\" appears twice");
    for (size_t f = 0; f < capture.frames.size(); ++f) {
        const FrameTiming& frame = capture.frames[f];
        if (frame.passGpuMs.size() != capture.passNames.size() || frame.passGpuStartMs.size() != capture.passNames.size())
            throw Error("profile report: frame " + std::to_string(f) + " does not have one time per pass (" +
                        std::to_string(capture.passNames.size()) + " passes)");
    }
}

template <typename SampleOf>
TimingStats summarizeFrames(const ProfileCapture& capture, SampleOf sampleOf) {
    std::vector<double> samples;
    samples.reserve(capture.frames.size());
    for (const FrameTiming& frame : capture.frames) samples.push_back(sampleOf(frame));
    return summarize(samples);
}

TimingStats summarizePass(const ProfileCapture& capture, size_t pass) {
    return summarizeFrames(capture, [pass](const FrameTiming& frame) { return frame.passGpuMs[pass]; });
}

nlohmann::ordered_json statsJson(const TimingStats& stats) {
    return {{"median_ms", stats.median}, {"mean_ms", stats.mean}, {"min_ms", stats.min}, {"max_ms", stats.max}};
}

std::string shortestText(double value) {
    char buffer[32];
    const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
    return std::string(buffer, result.ptr);
}

// RFC 4180: a field holding a separator, quote or line break is quoted, quotes doubled.
std::string csvField(const std::string& text) {
    if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
    std::string quoted = "\"";
    for (char c : text) {
        if (c == '"') quoted += '"';
        quoted += c;
    }
    return quoted + "\"";
}

constexpr double kMicrosecondsPerMs = 1000.0;
constexpr int kTracePid = 1;
constexpr int kGpuTrack = 1;
constexpr int kCpuTrack = 2;

nlohmann::ordered_json trackName(int tid, const char* name) {
    return {{"name", "thread_name"}, {"ph", "M"}, {"pid", kTracePid}, {"tid", tid}, {"args", {{"name", name}}}};
}

nlohmann::ordered_json completeEvent(const std::string& name, int tid, double startMs, double durationMs, size_t frame) {
    return {{"name", name},
            {"ph", "X"},
            {"pid", kTracePid},
            {"tid", tid},
            {"ts", startMs * kMicrosecondsPerMs},
            {"dur", durationMs * kMicrosecondsPerMs},
            {"args", {{"frame", frame}}}};
}

}  // namespace

nlohmann::ordered_json toJson(const ProfileCapture& capture) {
    validate(capture);
    nlohmann::ordered_json passes = nlohmann::ordered_json::object();
    for (size_t pass = 0; pass < capture.passNames.size(); ++pass)
        passes[capture.passNames[pass]] = statsJson(summarizePass(capture, pass));
    const TimingStats frame = summarizeFrames(capture, [](const FrameTiming& f) { return f.frameGpuMs; });
    const TimingStats record = summarizeFrames(capture, [](const FrameTiming& f) { return f.cpuRecordMs; });
    return {{"schema_version", kRenderReportSchemaVersion},
            {"device",
             {{"name", capture.device.name},
              {"driver", capture.device.driver},
              {"api_version", capture.device.apiVersion},
              {"timestamp_period_ns", capture.device.timestampPeriodNs}}},
            {"resolution", {capture.width, capture.height}},
            {"frame_count", capture.frames.size()},
            {"passes", passes},
            {"frame", statsJson(frame)},
            {"cpu", {{"compile_ms", capture.cpuCompileMs}, {"record_median_ms", record.median}}},
            {"graph_memory",
             {{"allocated_bytes", capture.graphAllocatedBytes},
              {"transient_bytes", capture.graphTransientBytes},
              {"bytes_per_pixel", double(capture.graphAllocatedBytes) / (double(capture.width) * capture.height)}}},
            {"cached_passes", capture.cachedPasses}};
}

std::string toCsv(const ProfileCapture& capture) {
    validate(capture);
    std::string csv = "pass,median_ms,mean_ms,min_ms,max_ms\n";
    for (size_t pass = 0; pass < capture.passNames.size(); ++pass) {
        const TimingStats stats = summarizePass(capture, pass);
        csv += csvField(capture.passNames[pass]);
        for (double value : {stats.median, stats.mean, stats.min, stats.max}) csv += "," + shortestText(value);
        csv += "\n";
    }
    return csv;
}

nlohmann::ordered_json toChromeTrace(const ProfileCapture& capture) {
    validate(capture);
    nlohmann::ordered_json events = nlohmann::ordered_json::array();
    events.push_back(trackName(kGpuTrack, "GPU"));
    events.push_back(trackName(kCpuTrack, "CPU"));
    for (size_t f = 0; f < capture.frames.size(); ++f) {
        const FrameTiming& frame = capture.frames[f];
        for (size_t pass = 0; pass < capture.passNames.size(); ++pass)
            events.push_back(completeEvent(capture.passNames[pass], kGpuTrack, frame.gpuStartMs + frame.passGpuStartMs[pass],
                                           frame.passGpuMs[pass], f));
        // The CPU and GPU clocks are not correlated; the recording is drawn where its
        // frame starts on the GPU so that the two tracks line up frame by frame.
        events.push_back(completeEvent("record", kCpuTrack, frame.gpuStartMs, frame.cpuRecordMs, f));
    }
    return {{"traceEvents", events}, {"displayTimeUnit", "ms"}};
}

void writeJsonAtomically(const std::filesystem::path& path, const nlohmann::ordered_json& document) {
    // Invalid UTF-8 (from a driver string, say) becomes U+FFFD instead of failing the write.
    writeFileAtomically(path, document.dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace) + "\n");
}

}  // namespace lw
