#pragma once
// What the profiler measures over a run, and the report formats it is written in
// (docs/reports.md describes the fields).
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace lw {

struct DeviceDescription {
    std::string name;
    std::string driver;
    std::string apiVersion;    // "1.3.255"
    double timestampPeriodNs;  // VkPhysicalDeviceLimits::timestampPeriod
};

struct FrameTiming {
    std::vector<double> passGpuMs;  // one per ProfileCapture::passNames entry
    double frameGpuMs;
    double cpuRecordMs;                  // time spent recording the command buffer
    double gpuStartMs;                   // start of the frame on the GPU time line, relative to the first frame
    std::vector<double> passGpuStartMs;  // start of each pass relative to gpuStartMs
};

struct ProfileCapture {
    DeviceDescription device;
    uint32_t width;
    uint32_t height;
    std::vector<std::string> passNames;  // unique, in execution order
    std::vector<FrameTiming> frames;
    double cpuCompileMs;  // shader and pipeline compilation
    // The render graph's own device memory (GraphStatistics): what its blocks take, and what
    // its transients would take unaliased.
    uint64_t graphAllocatedBytes = 0, graphTransientBytes = 0;
    // Passes the last frame kept from the frame before (RenderGraph::skippedPasses).
    std::vector<std::string> cachedPasses;
};

// The writers throw lw::Error when the capture has no frames, repeats a pass name, or
// a frame's per-pass vectors do not match passNames in length.

// Version of the JSON summary, "MAJOR.MINOR" (docs/reports.md): a minor version only adds
// fields; a new major changes or removes one.
inline constexpr const char* kRenderReportSchemaVersion = "2.1";

// Summary statistics; ordered so the passes keep their execution order.
nlohmann::ordered_json toJson(const ProfileCapture& capture);

// Header "pass,median_ms,mean_ms,min_ms,max_ms" and one row per pass; numbers are the
// shortest text that reads back to the same double.
std::string toCsv(const ProfileCapture& capture);

// Chrome trace event format (chrome://tracing, Perfetto): every pass of every frame on
// a "GPU" track, the command buffer recording time of each frame on a "CPU" track.
nlohmann::ordered_json toChromeTrace(const ProfileCapture& capture);

// Pretty-printed, through writeFileAtomically. Throws lw::Error naming path.
void writeJsonAtomically(const std::filesystem::path& path, const nlohmann::ordered_json& document);

}  // namespace lw
