#include "sweep_report.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "lightwarp/atomic_file.hpp"

namespace lw::cli {
namespace {

nlohmann::ordered_json statsJson(const TimingStats& stats) {
    return {{"median_ms", stats.median}, {"mean_ms", stats.mean}, {"min_ms", stats.min}, {"max_ms", stats.max}};
}

nlohmann::ordered_json fitJson(const std::optional<LineFit>& fit) {
    if (!fit) return nlohmann::ordered_json::object();
    return {{"slope_ms", fit->slope}, {"intercept_ms", fit->intercept}, {"r2", fit->r2}};
}

std::string number(double value, int precision = 3) {
    std::ostringstream text;
    text.precision(precision);
    text << value;
    return text.str();
}

const char* const kColors[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2", "#17becf"};

struct Curve {
    std::string name;
    std::vector<std::pair<double, double>> points;
    std::optional<LineFit> fit;
};

// A line chart with points, optional fitted lines, axes with ticks, and a legend.
std::string lineChart(const std::string& title, const std::string& xLabel, const std::string& yLabel,
                      const std::vector<Curve>& curves) {
    const double width = 720, height = 440, left = 70, right = 170, top = 40, bottom = 55;
    double xMin = 1e300, xMax = -1e300, yMin = 0, yMax = -1e300;
    for (const Curve& curve : curves)
        for (const auto& [x, y] : curve.points) {
            xMin = std::min(xMin, x), xMax = std::max(xMax, x);
            yMin = std::min(yMin, y), yMax = std::max(yMax, y);
        }
    if (xMin > xMax) xMin = 0, xMax = 1;
    if (xMax == xMin) xMax = xMin + 1;
    if (yMax <= yMin) yMax = yMin + 1;
    yMax *= 1.08;
    auto px = [&](double x) { return left + (x - xMin) / (xMax - xMin) * (width - left - right); };
    auto py = [&](double y) { return height - bottom - (y - yMin) / (yMax - yMin) * (height - top - bottom); };
    std::ostringstream svg;
    svg << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width << "\" height=\"" << height
        << "\" font-family=\"Helvetica,Arial,sans-serif\" font-size=\"12\">\n"
        << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
        << "<text x=\"" << width / 2 << "\" y=\"22\" text-anchor=\"middle\" font-size=\"14\">" << escapeXml(title) << "</text>\n";
    for (int i = 0; i <= 5; ++i) {
        const double x = xMin + (xMax - xMin) * i / 5, y = yMin + (yMax - yMin) * i / 5;
        svg << "<line x1=\"" << px(x) << "\" y1=\"" << py(yMin) << "\" x2=\"" << px(x) << "\" y2=\"" << py(yMin) + 5
            << "\" stroke=\"black\"/><text x=\"" << px(x) << "\" y=\"" << py(yMin) + 18 << "\" text-anchor=\"middle\">"
            << number(x) << "</text>\n";
        svg << "<line x1=\"" << left << "\" y1=\"" << py(y) << "\" x2=\"" << width - right << "\" y2=\"" << py(y)
            << "\" stroke=\"#e5e5e5\"/><text x=\"" << left - 6 << "\" y=\"" << py(y) + 4 << "\" text-anchor=\"end\">" << number(y)
            << "</text>\n";
    }
    svg << "<line x1=\"" << left << "\" y1=\"" << py(yMin) << "\" x2=\"" << width - right << "\" y2=\"" << py(yMin)
        << "\" stroke=\"black\"/><line x1=\"" << left << "\" y1=\"" << top << "\" x2=\"" << left << "\" y2=\"" << py(yMin)
        << "\" stroke=\"black\"/>\n";
    svg << "<text x=\"" << (left + width - right) / 2 << "\" y=\"" << height - 12 << "\" text-anchor=\"middle\">"
        << escapeXml(xLabel) << "</text>\n";
    svg << "<text transform=\"translate(16," << (top + height - bottom) / 2 << ") rotate(-90)\" text-anchor=\"middle\">"
        << escapeXml(yLabel) << "</text>\n";
    for (size_t c = 0; c < curves.size(); ++c) {
        const Curve& curve = curves[c];
        const char* color = kColors[c % std::size(kColors)];
        std::string path;
        for (const auto& [x, y] : curve.points) {
            path += (path.empty() ? "M" : " L") + number(px(x), 6) + "," + number(py(y), 6);
            svg << "<circle cx=\"" << px(x) << "\" cy=\"" << py(y) << "\" r=\"3.5\" fill=\"" << color << "\"/>\n";
        }
        svg << "<path d=\"" << path << "\" fill=\"none\" stroke=\"" << color << "\" stroke-opacity=\"0.35\"/>\n";
        if (curve.fit)
            svg << "<line x1=\"" << px(xMin) << "\" y1=\"" << py(curve.fit->intercept + curve.fit->slope * xMin) << "\" x2=\""
                << px(xMax) << "\" y2=\"" << py(curve.fit->intercept + curve.fit->slope * xMax) << "\" stroke=\"" << color
                << "\" stroke-dasharray=\"6,4\"/>\n";
        const double ly = top + 18 * c + 10;
        svg << "<rect x=\"" << width - right + 12 << "\" y=\"" << ly - 8 << "\" width=\"10\" height=\"10\" fill=\"" << color
            << "\"/><text x=\"" << width - right + 28 << "\" y=\"" << ly + 1 << "\">" << escapeXml(curve.name)
            << (curve.fit ? " (fit dashed)" : "") << "</text>\n";
    }
    svg << "</svg>\n";
    return svg.str();
}

}  // namespace

std::string escapeXml(const std::string& text) {
    std::string out;
    for (char c : text) {
        switch (c) {
            case '<': out += "&lt;"; break;
            case '>': out += "&gt;"; break;
            case '&': out += "&amp;"; break;
            case '"': out += "&quot;"; break;
            default: out += c;
        }
    }
    return out;
}

std::optional<LineFit> SweepSeries::fit() const {
    if (points.size() < 2) return std::nullopt;
    std::vector<double> x, y;
    for (const SweepPoint& point : points) x.push_back(point.value), y.push_back(point.frame.median);
    if (std::all_of(x.begin(), x.end(), [&](double v) { return v == x.front(); })) return std::nullopt;
    return fitLine(x, y);
}

nlohmann::ordered_json SweepReport::toJson() const {
    nlohmann::ordered_json document;
    document["schema_version"] = schemaVersion;
    document["device"] = {{"name", device.name},
                          {"driver", device.driver},
                          {"api_version", device.apiVersion},
                          {"timestamp_period_ns", device.timestampPeriodNs}};
    document["resolution"] = {width, height};
    document["model"] = model;
    document["sweep"] = sweep;
    document["value_label"] = valueLabel;
    document["frames"] = frames;
    document["warmup"] = warmup;
    document["copy_floor_ms"] = copyFloorMs;
    if (interrupted) document["interrupted"] = true;
    document["series"] = nlohmann::ordered_json::array();
    for (const SweepSeries& s : series) {
        nlohmann::ordered_json entry;
        entry["name"] = s.name;
        entry["points"] = nlohmann::ordered_json::array();
        std::vector<std::string> passNames;
        for (const SweepPoint& point : s.points) {
            nlohmann::ordered_json p;
            p["value"] = point.value;
            p["total_ms"] = point.frame.median;
            p["fps"] = point.fps();
            p["frame"] = statsJson(point.frame);
            if (point.graphBytesPerPixel) p["graph_bytes_per_pixel"] = *point.graphBytesPerPixel;
            p["passes"] = nlohmann::ordered_json::object();
            for (const PassTiming& pass : point.passes) {
                p["passes"][pass.name] = statsJson(pass.stats);
                if (std::find(passNames.begin(), passNames.end(), pass.name) == passNames.end()) passNames.push_back(pass.name);
            }
            entry["points"].push_back(std::move(p));
        }
        entry["fit"] = fitJson(s.fit());
        // One fit per pass that appears at every point: how each pass scales.
        nlohmann::ordered_json passFits = nlohmann::ordered_json::object();
        for (const std::string& name : passNames) {
            std::vector<double> x, y;
            for (const SweepPoint& point : s.points)
                for (const PassTiming& pass : point.passes)
                    if (pass.name == name) x.push_back(point.value), y.push_back(pass.stats.median);
            if (x.size() == s.points.size() && x.size() >= 2 && x.front() != x.back()) passFits[name] = fitJson(fitLine(x, y));
        }
        entry["pass_fits"] = std::move(passFits);
        document["series"].push_back(std::move(entry));
    }
    document["targets"] = nlohmann::ordered_json::array();
    for (const SweepTarget& target : targets)
        document["targets"].push_back({{"target", target.description}, {"measured", target.measured}, {"met", target.met}});
    document["paper"] = paperNotes;
    return document;
}

std::string SweepReport::toCsv() const {
    std::ostringstream csv;
    csv.precision(9);
    csv << "series,value,pass,median_ms,mean_ms,min_ms,max_ms\n";
    for (const SweepSeries& s : series)
        for (const SweepPoint& point : s.points) {
            csv << s.name << ',' << point.value << ",frame," << point.frame.median << ',' << point.frame.mean << ','
                << point.frame.min << ',' << point.frame.max << '\n';
            for (const PassTiming& pass : point.passes)
                csv << s.name << ',' << point.value << ',' << pass.name << ',' << pass.stats.median << ',' << pass.stats.mean
                    << ',' << pass.stats.min << ',' << pass.stats.max << '\n';
        }
    return csv.str();
}

void SweepReport::writePlotsAndPage(const std::filesystem::path& directory, const std::string& baselineSeries) const {
    const std::string subtitle = device.name + ", " + std::to_string(width) + "x" + std::to_string(height);
    std::vector<Curve> cost;
    for (const SweepSeries& s : series) {
        Curve curve{s.name, {}, s.fit()};
        for (const SweepPoint& point : s.points) curve.points.emplace_back(point.value, point.frame.median);
        cost.push_back(std::move(curve));
    }
    writeFileAtomically(directory / "cost.svg", lineChart("GPU frame time vs " + valueLabel + " (" + subtitle + ")", valueLabel,
                                                          "GPU ms per frame (median)", cost));

    const auto baseline =
        std::find_if(series.begin(), series.end(), [&](const SweepSeries& s) { return s.name == baselineSeries; });
    const bool haveLoss = baseline != series.end() && !baseline->points.empty();
    if (haveLoss) {
        std::vector<Curve> loss;
        for (const SweepSeries& s : series) {
            if (s.name == baselineSeries) continue;
            Curve curve{s.name, {}, std::nullopt};
            for (size_t i = 0; i < s.points.size() && i < baseline->points.size(); ++i)
                curve.points.emplace_back(s.points[i].value, baseline->points[i].fps() - s.points[i].fps());
            loss.push_back(std::move(curve));
        }
        writeFileAtomically(
            directory / "fps_loss.svg",
            lineChart("Frame-rate loss against '" + baselineSeries + "' (" + subtitle + ")", valueLabel, "fps lost", loss));
    }

    std::ostringstream html;
    html << "<!doctype html>\n<html><head><meta charset=\"utf-8\"><title>lightwarp profile: " << escapeXml(sweep)
         << "</title>\n<style>body{font-family:Helvetica,Arial,sans-serif;margin:2em;max-width:1100px}"
            "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #ccc;padding:3px 8px;text-align:right}"
            "th{background:#f0f0f0}.no{color:#b00}.yes{color:#070}</style></head><body>\n";
    html << "<h1>lightwarp profile: " << escapeXml(sweep) << " sweep</h1>\n<p>" << escapeXml(device.name) << " (driver "
         << escapeXml(device.driver) << ", Vulkan " << escapeXml(device.apiVersion) << "), " << width << "x" << height
         << ", model " << escapeXml(model) << ", " << frames << " timed frames after " << warmup
         << " warm-up frames per point. Copy floor (one full-resolution rgba16f copy pass): " << number(copyFloorMs)
         << " ms.</p>\n";
    html << "<img src=\"cost.svg\" alt=\"cost plot\">\n";
    if (haveLoss) html << "<img src=\"fps_loss.svg\" alt=\"frame-rate loss plot\">\n";
    html << "<h2>Targets</h2>\n<table><tr><th>target</th><th>measured</th><th>met</th></tr>\n";
    for (const SweepTarget& target : targets)
        html << "<tr><td style=\"text-align:left\">" << escapeXml(target.description) << "</td><td>" << escapeXml(target.measured)
             << "</td><td class=\"" << (target.met ? "yes\">yes" : "no\">no") << "</td></tr>\n";
    html << "</table>\n<h2>Fits (frame median against " << escapeXml(valueLabel) << ")</h2>\n"
         << "<table><tr><th>series</th><th>slope ms</th><th>intercept ms</th><th>r&sup2;</th></tr>\n";
    for (const SweepSeries& s : series)
        if (auto fit = s.fit())
            html << "<tr><td style=\"text-align:left\">" << escapeXml(s.name) << "</td><td>" << number(fit->slope, 4)
                 << "</td><td>" << number(fit->intercept, 4) << "</td><td>" << number(fit->r2, 4) << "</td></tr>\n";
    html << "</table>\n<h2>The paper's numbers (GeForce 8800 GTX, 800x600, its hardware, not this run)</h2>\n<ul>\n";
    for (const std::string& note : paperNotes) html << "<li>" << escapeXml(note) << "</li>\n";
    html << "</ul>\n";
    for (const SweepSeries& s : series) {
        html << "<h2>Series '" << escapeXml(s.name) << "' (median GPU ms)</h2>\n<table><tr><th>" << escapeXml(valueLabel)
             << "</th><th>frame</th><th>fps</th>";
        std::vector<std::string> names;
        for (const SweepPoint& point : s.points)
            for (const PassTiming& pass : point.passes)
                if (std::find(names.begin(), names.end(), pass.name) == names.end()) names.push_back(pass.name);
        for (const std::string& name : names) html << "<th>" << escapeXml(name) << "</th>";
        html << "</tr>\n";
        for (const SweepPoint& point : s.points) {
            html << "<tr><td>" << number(point.value) << "</td><td>" << number(point.frame.median) << "</td><td>"
                 << number(point.fps()) << "</td>";
            for (const std::string& name : names) {
                auto pass =
                    std::find_if(point.passes.begin(), point.passes.end(), [&](const PassTiming& p) { return p.name == name; });
                html << "<td>" << (pass == point.passes.end() ? "" : number(pass->stats.median)) << "</td>";
            }
            html << "</tr>\n";
        }
        html << "</table>\n";
    }
    html << "<p>Raw data: <a href=\"report.json\">report.json</a>, <a href=\"report.csv\">report.csv</a>, "
            "<a href=\"trace.json\">trace.json</a> (open in Perfetto or chrome://tracing).</p>\n</body></html>\n";
    writeFileAtomically(directory / "index.html", html.str());
}

}  // namespace lw::cli
