#pragma once
// The report of `lightwarp profile` (docs/profile_report.md): a sweep over one setting,
// several series measured in the same run, line fits, the copy floor, the paper's
// numbers, pass/fail of the targets, written as JSON, CSV, SVG plots and an HTML page.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "lightwarp/profile_report.hpp"
#include "lightwarp/timing_stats.hpp"

namespace lw::cli {

// Text for an XML/HTML element or attribute value: < > & " escaped.
std::string escapeXml(const std::string& text);

struct PassTiming {
    std::string name;
    TimingStats stats;
};

struct SweepPoint {
    double value = 0;
    TimingStats frame;  // GPU time of whole frames
    std::vector<PassTiming> passes;
    // The measured graph's allocated device memory (it does not cache); none for a series made
    // from another's passes (resolution, triangles: one per node).
    std::optional<double> graphBytesPerPixel;
    double fps() const { return frame.median > 0 ? 1000.0 / frame.median : 0; }
};

struct SweepSeries {
    std::string name;
    std::vector<SweepPoint> points;
    std::optional<LineFit> fit() const;  // of frame median against value
};

struct SweepTarget {
    std::string description;
    std::string measured;
    bool met = false;
};

struct SweepReport {
    std::string schemaVersion = "2.1";  // docs/profile_report.md: "MAJOR.MINOR"
    DeviceDescription device;
    uint32_t width = 0, height = 0;
    std::string sweep;
    std::string valueLabel;  // axis label of the swept value
    uint32_t frames = 0, warmup = 0;
    double copyFloorMs = 0;
    std::vector<SweepSeries> series;
    std::vector<SweepTarget> targets;
    std::vector<std::string> paperNotes;  // the seed's numbers, for comparison
    std::string model;
    bool interrupted = false;  // a signal stopped the sweep: the points measured until then

    nlohmann::ordered_json toJson() const;
    std::string toCsv() const;
    // cost.svg, fps_loss.svg (when a baseline series exists), index.html; plus the
    // report.json, report.csv written by the caller.
    void writePlotsAndPage(const std::filesystem::path& directory, const std::string& baselineSeries) const;
};

}  // namespace lw::cli
