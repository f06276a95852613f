// Timing statistics, the profile report writers and atomic file writes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <map>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "gpu_test.hpp"
#include "lightwarp/atomic_file.hpp"
#include "lightwarp/error.hpp"
#include "lightwarp/profile_report.hpp"
#include "lightwarp/timing_stats.hpp"

namespace fs = std::filesystem;

namespace {

// Fresh inputs every run; the seed is printed so a failure can be replayed.
// The obvious sort-based computation that lw::summarize must agree with.
// The mean is summed in the given order, as the order changes the rounding.
lw::TimingStats referenceStats(std::vector<double> samples) {
    const size_t n = samples.size();
    const double mean = std::accumulate(samples.begin(), samples.end(), 0.0) / static_cast<double>(n);
    std::sort(samples.begin(), samples.end());
    const double median = n % 2 == 1 ? samples[n / 2] : (samples[n / 2 - 1] + samples[n / 2]) / 2;
    return {median, mean, samples.front(), samples.back(), n};
}

std::string readFile(const fs::path& path) {
    std::ifstream file(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(file), std::istreambuf_iterator<char>()};
}

std::vector<fs::path> directoryEntries(const fs::path& directory) {
    std::vector<fs::path> entries;
    for (const auto& entry : fs::directory_iterator(directory)) entries.push_back(entry.path().filename());
    std::sort(entries.begin(), entries.end());
    return entries;
}

std::string errorMessageOf(const std::function<void()>& action) {
    try {
        action();
    } catch (const lw::Error& error) {
        return error.what();
    }
    ADD_FAILURE() << "no lw::Error thrown";
    return {};
}

class ScratchDirectory : public ::testing::Test {
protected:
    void SetUp() override { directory_ = lw::test::makeTempDir("lightwarp-reports"); }
    fs::path directory_;
};

// ---------------------------------------------------------------------------------------

TEST(Summarize, MatchesSortBasedComputationForOddAndEvenCounts) {
    std::mt19937_64 rng(lw::test::testSeed());
    std::lognormal_distribution<double> milliseconds(0.0, 1.0);
    for (size_t count = 1; count <= 64; ++count) {
        std::vector<double> samples(count);
        for (double& sample : samples) sample = milliseconds(rng);
        const lw::TimingStats expected = referenceStats(samples);
        const lw::TimingStats actual = lw::summarize(samples);
        EXPECT_EQ(actual.median, expected.median) << "count " << count;
        EXPECT_DOUBLE_EQ(actual.mean, expected.mean) << "count " << count;
        EXPECT_EQ(actual.min, expected.min) << "count " << count;
        EXPECT_EQ(actual.max, expected.max) << "count " << count;
        EXPECT_EQ(actual.count, count);
    }
}

TEST(Summarize, EvenCountMedianIsMeanOfMiddlePair) {
    const std::vector<double> samples = {4.0, 1.0, 3.0, 10.0};
    EXPECT_EQ(lw::summarize(samples).median, 3.5);
}

TEST(Summarize, RejectsEmptyAndNonFiniteSamples) {
    EXPECT_THROW(lw::summarize({}), lw::Error);
    const std::vector<double> withNan = {1.0, std::nan(""), 2.0};
    EXPECT_NE(errorMessageOf([&] { lw::summarize(withNan); }).find("sample 1"), std::string::npos);
}

TEST(FitLine, RecoversSlopeAndInterceptOfNoisyLines) {
    std::mt19937_64 rng(lw::test::testSeed());
    std::uniform_real_distribution<double> slopeMagnitude(0.5, 5.0), intercept(-10.0, 10.0), xs(0.0, 100.0);
    std::normal_distribution<double> noise(0.0, 0.5);
    for (int line = 0; line < 20; ++line) {
        const double slope = (rng() % 2 ? 1.0 : -1.0) * slopeMagnitude(rng);
        const double offset = intercept(rng);
        std::vector<double> x(200), y(200);
        for (size_t i = 0; i < x.size(); ++i) {
            x[i] = xs(rng);
            y[i] = slope * x[i] + offset + noise(rng);
        }
        const lw::LineFit fit = lw::fitLine(x, y);
        // Standard errors here are about 0.0013 (slope) and 0.07 (intercept).
        EXPECT_NEAR(fit.slope, slope, 0.01);
        EXPECT_NEAR(fit.intercept, offset, 0.5);
        EXPECT_GT(fit.r2, 0.99);

        // The textbook normal equations in long double: the same least squares solution.
        long double sx = 0, sy = 0, sxx = 0, sxy = 0;
        for (size_t i = 0; i < x.size(); ++i) {
            sx += x[i];
            sy += y[i];
            sxx += static_cast<long double>(x[i]) * x[i];
            sxy += static_cast<long double>(x[i]) * y[i];
        }
        const long double n = static_cast<long double>(x.size());
        const long double referenceSlope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
        const long double referenceIntercept = (sy - referenceSlope * sx) / n;
        EXPECT_NEAR(fit.slope, static_cast<double>(referenceSlope), 1e-9);
        EXPECT_NEAR(fit.intercept, static_cast<double>(referenceIntercept), 1e-7);
    }
}

TEST(FitLine, ExactLinesHaveR2One) {
    std::mt19937_64 rng(lw::test::testSeed());
    std::uniform_real_distribution<double> coefficient(-100.0, 100.0), xs(-1000.0, 1000.0);
    for (int line = 0; line < 20; ++line) {
        const double slope = coefficient(rng), offset = coefficient(rng);
        std::vector<double> x(2 + rng() % 50), y(x.size());
        for (size_t i = 0; i < x.size(); ++i) {
            x[i] = xs(rng);
            y[i] = slope * x[i] + offset;
        }
        if (std::all_of(x.begin(), x.end(), [&](double v) { return v == x[0]; })) continue;
        const lw::LineFit fit = lw::fitLine(x, y);
        EXPECT_NEAR(fit.r2, 1.0, 1e-12);
        EXPECT_NEAR(fit.slope, slope, 1e-9 * std::abs(slope) + 1e-9);
        EXPECT_NEAR(fit.intercept, offset, 1e-6);
    }
    const std::vector<double> x = {1.0, 2.0, 3.0}, flat = {7.0, 7.0, 7.0};
    const lw::LineFit horizontal = lw::fitLine(x, flat);
    EXPECT_EQ(horizontal.r2, 1.0);
    EXPECT_EQ(horizontal.slope, 0.0);
    EXPECT_EQ(horizontal.intercept, 7.0);
}

TEST(FitLine, UnrelatedNoiseHasR2NearZero) {
    std::mt19937_64 rng(lw::test::testSeed());
    std::uniform_real_distribution<double> uniform(0.0, 1.0);
    std::vector<double> x(4000), y(4000);
    for (size_t i = 0; i < x.size(); ++i) {
        x[i] = uniform(rng);
        y[i] = uniform(rng);
    }
    // n * r2 is about chi-squared with one degree of freedom: 0.01 is 40 times its mean.
    const lw::LineFit fit = lw::fitLine(x, y);
    EXPECT_GE(fit.r2, 0.0);
    EXPECT_LT(fit.r2, 0.01);
}

TEST(FitLine, RejectsDegenerateInput) {
    const std::vector<double> same = {2.0, 2.0, 2.0}, y = {1.0, 2.0, 3.0}, shorter = {1.0, 2.0};
    EXPECT_THROW(lw::fitLine(same, y), lw::Error);
    EXPECT_THROW(lw::fitLine(shorter, y), lw::Error);
    EXPECT_THROW(lw::fitLine(std::span(y).first(1), std::span(y).first(1)), lw::Error);
}

// ---------------------------------------------------------------------------------------

// Passes back to back on the GPU with random gaps, frames one after another.
lw::ProfileCapture randomCapture(std::mt19937_64& rng) {
    std::vector<std::string> names = {"gbuffer", "curvature, view space", "warp \"lights\"", "shade", "tone_map", "bloom",
                                      "present"};
    std::shuffle(names.begin(), names.end(), rng);
    names.resize(1 + rng() % names.size());
    std::uniform_real_distribution<double> duration(0.01, 3.0), gap(0.0, 0.05);

    lw::ProfileCapture capture{{"Test GPU", "test driver 1.0", "1.3.255", 1.0 + duration(rng)},
                               static_cast<uint32_t>(1 + rng() % 4096),
                               static_cast<uint32_t>(1 + rng() % 4096),
                               names,
                               {},
                               100.0 * duration(rng)};
    double frameStart = 0.0;
    for (size_t f = 0, frames = 1 + rng() % 24; f < frames; ++f) {
        lw::FrameTiming frame{{}, 0.0, duration(rng), frameStart, {}};
        double passStart = gap(rng);
        for (size_t pass = 0; pass < names.size(); ++pass) {
            frame.passGpuStartMs.push_back(passStart);
            frame.passGpuMs.push_back(duration(rng));
            passStart += frame.passGpuMs.back() + gap(rng);
        }
        frame.frameGpuMs = passStart;
        capture.frames.push_back(frame);
        frameStart += passStart + 10.0 * gap(rng) + 5.0;
    }
    capture.graphTransientBytes = rng() % (uint64_t(1) << 34);
    capture.graphAllocatedBytes = capture.graphTransientBytes / (1 + rng() % 4);
    for (const std::string& name : names)
        if (rng() % 2) capture.cachedPasses.push_back(name);
    return capture;
}

std::vector<double> passSamples(const lw::ProfileCapture& capture, size_t pass) {
    std::vector<double> samples;
    for (const lw::FrameTiming& frame : capture.frames) samples.push_back(frame.passGpuMs[pass]);
    return samples;
}

void expectStatsJson(const nlohmann::ordered_json& json, const lw::TimingStats& expected) {
    ASSERT_EQ(json.size(), 4u);
    EXPECT_DOUBLE_EQ(json.at("median_ms").get<double>(), expected.median);
    EXPECT_DOUBLE_EQ(json.at("mean_ms").get<double>(), expected.mean);
    EXPECT_DOUBLE_EQ(json.at("min_ms").get<double>(), expected.min);
    EXPECT_DOUBLE_EQ(json.at("max_ms").get<double>(), expected.max);
}

std::vector<std::string> keysOf(const nlohmann::ordered_json& object) {
    std::vector<std::string> keys;
    for (const auto& item : object.items()) keys.push_back(item.key());
    return keys;
}

TEST(ProfileJson, HasTheDocumentedFieldsInOrder) {
    std::mt19937_64 rng(lw::test::testSeed());
    for (int trial = 0; trial < 10; ++trial) {
        const lw::ProfileCapture capture = randomCapture(rng);
        // Through text and back, as a reader of the file sees it.
        const auto json = nlohmann::ordered_json::parse(lw::toJson(capture).dump());

        EXPECT_EQ(keysOf(json), (std::vector<std::string>{"schema_version", "device", "resolution", "frame_count", "passes",
                                                          "frame", "cpu", "graph_memory", "cached_passes"}));
        EXPECT_EQ(json["schema_version"], "2.1");
        EXPECT_EQ(keysOf(json["device"]), (std::vector<std::string>{"name", "driver", "api_version", "timestamp_period_ns"}));
        EXPECT_EQ(json["device"]["name"], capture.device.name);
        EXPECT_EQ(json["device"]["driver"], capture.device.driver);
        EXPECT_EQ(json["device"]["api_version"], capture.device.apiVersion);
        EXPECT_DOUBLE_EQ(json["device"]["timestamp_period_ns"].get<double>(), capture.device.timestampPeriodNs);
        EXPECT_EQ(json["resolution"], nlohmann::ordered_json::array({capture.width, capture.height}));
        EXPECT_EQ(json["frame_count"].get<size_t>(), capture.frames.size());

        EXPECT_EQ(keysOf(json["passes"]), capture.passNames);
        for (size_t pass = 0; pass < capture.passNames.size(); ++pass)
            expectStatsJson(json["passes"][capture.passNames[pass]], referenceStats(passSamples(capture, pass)));

        std::vector<double> frameMs, recordMs;
        for (const lw::FrameTiming& frame : capture.frames) {
            frameMs.push_back(frame.frameGpuMs);
            recordMs.push_back(frame.cpuRecordMs);
        }
        expectStatsJson(json["frame"], referenceStats(frameMs));
        EXPECT_EQ(keysOf(json["cpu"]), (std::vector<std::string>{"compile_ms", "record_median_ms"}));
        EXPECT_DOUBLE_EQ(json["cpu"]["compile_ms"].get<double>(), capture.cpuCompileMs);
        EXPECT_DOUBLE_EQ(json["cpu"]["record_median_ms"].get<double>(), referenceStats(recordMs).median);
        EXPECT_EQ(keysOf(json["graph_memory"]),
                  (std::vector<std::string>{"allocated_bytes", "transient_bytes", "bytes_per_pixel"}));
        EXPECT_EQ(json["graph_memory"]["allocated_bytes"].get<uint64_t>(), capture.graphAllocatedBytes);
        EXPECT_EQ(json["graph_memory"]["transient_bytes"].get<uint64_t>(), capture.graphTransientBytes);
        EXPECT_DOUBLE_EQ(json["graph_memory"]["bytes_per_pixel"].get<double>(),
                         double(capture.graphAllocatedBytes) / (double(capture.width) * double(capture.height)));
        EXPECT_EQ(json["cached_passes"].get<std::vector<std::string>>(), capture.cachedPasses);
    }
}

TEST(ProfileJson, RejectsInconsistentCaptures) {
    std::mt19937_64 rng(lw::test::testSeed());
    lw::ProfileCapture capture = randomCapture(rng);

    lw::ProfileCapture noFrames = capture;
    noFrames.frames.clear();
    EXPECT_THROW(lw::toJson(noFrames), lw::Error);

    lw::ProfileCapture missingTime = capture;
    missingTime.frames.back().passGpuMs.pop_back();
    EXPECT_THROW(lw::toCsv(missingTime), lw::Error);

    lw::ProfileCapture missingStart = capture;
    missingStart.frames.front().passGpuStartMs.push_back(0.0);
    EXPECT_THROW(lw::toChromeTrace(missingStart), lw::Error);

    lw::ProfileCapture duplicate = capture;
    duplicate.passNames.push_back(duplicate.passNames.front());
    for (lw::FrameTiming& frame : duplicate.frames) {
        frame.passGpuMs.push_back(1.0);
        frame.passGpuStartMs.push_back(frame.frameGpuMs);
    }
    EXPECT_NE(errorMessageOf([&] { lw::toJson(duplicate); }).find(capture.passNames.front()), std::string::npos);
}

// RFC 4180 reader, written separately from the writer's quoting.
std::vector<std::vector<std::string>> parseCsv(const std::string& text) {
    std::vector<std::vector<std::string>> rows;
    std::vector<std::string> row;
    std::string field;
    bool quoted = false;
    for (size_t i = 0; i < text.size(); ++i) {
        const char c = text[i];
        if (quoted) {
            if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') {
                field += '"';
                ++i;
            } else if (c == '"') {
                quoted = false;
            } else {
                field += c;
            }
        } else if (c == '"') {
            quoted = true;
        } else if (c == ',') {
            row.push_back(field);
            field.clear();
        } else if (c == '\n') {
            row.push_back(field);
            field.clear();
            rows.push_back(row);
            row.clear();
        } else {
            field += c;
        }
    }
    EXPECT_FALSE(quoted) << "unterminated quote";
    EXPECT_TRUE(row.empty() && field.empty()) << "last row has no line break";
    return rows;
}

TEST(ProfileCsv, HasOneRowPerPassThatParsesBack) {
    std::mt19937_64 rng(lw::test::testSeed());
    for (int trial = 0; trial < 10; ++trial) {
        const lw::ProfileCapture capture = randomCapture(rng);
        const auto rows = parseCsv(lw::toCsv(capture));
        ASSERT_EQ(rows.size(), capture.passNames.size() + 1);
        EXPECT_EQ(rows[0], (std::vector<std::string>{"pass", "median_ms", "mean_ms", "min_ms", "max_ms"}));
        for (size_t pass = 0; pass < capture.passNames.size(); ++pass) {
            const auto& row = rows[pass + 1];
            ASSERT_EQ(row.size(), 5u);
            EXPECT_EQ(row[0], capture.passNames[pass]);
            const lw::TimingStats expected = referenceStats(passSamples(capture, pass));
            EXPECT_DOUBLE_EQ(std::stod(row[1]), expected.median);
            EXPECT_DOUBLE_EQ(std::stod(row[2]), expected.mean);
            EXPECT_DOUBLE_EQ(std::stod(row[3]), expected.min);
            EXPECT_DOUBLE_EQ(std::stod(row[4]), expected.max);
        }
    }
}

TEST(ChromeTrace, HasOneGpuEventPerPassPerFrameAndNamedTracks) {
    std::mt19937_64 rng(lw::test::testSeed());
    for (int trial = 0; trial < 10; ++trial) {
        const lw::ProfileCapture capture = randomCapture(rng);
        const auto trace = nlohmann::json::parse(lw::toChromeTrace(capture).dump());
        EXPECT_EQ(trace.at("displayTimeUnit"), "ms");
        const auto& events = trace.at("traceEvents");
        ASSERT_TRUE(events.is_array());

        std::map<int, std::string> trackNames;
        // [frame][pass] -> how many GPU events, and their start times in trace order.
        std::vector<std::vector<int>> gpuEvents(capture.frames.size(), std::vector<int>(capture.passNames.size()));
        std::vector<std::vector<double>> gpuStarts(capture.frames.size());
        std::vector<int> cpuEvents(capture.frames.size());
        for (const auto& event : events) {
            EXPECT_EQ(event.at("pid"), 1);
            const int tid = event.at("tid").get<int>();
            if (event.at("ph") == "M") {
                EXPECT_EQ(event.at("name"), "thread_name");
                trackNames[tid] = event.at("args").at("name").get<std::string>();
                continue;
            }
            ASSERT_EQ(event.at("ph"), "X");
            const size_t f = event.at("args").at("frame").get<size_t>();
            ASSERT_LT(f, capture.frames.size());
            const lw::FrameTiming& frame = capture.frames[f];
            const double ts = event.at("ts").get<double>(), dur = event.at("dur").get<double>();
            if (tid == 2) {
                ++cpuEvents[f];
                EXPECT_NEAR(dur, frame.cpuRecordMs * 1000.0, 1e-9);
                continue;
            }
            ASSERT_EQ(tid, 1);
            const auto name = event.at("name").get<std::string>();
            const auto pass = std::find(capture.passNames.begin(), capture.passNames.end(), name);
            ASSERT_NE(pass, capture.passNames.end()) << name;
            const size_t p = static_cast<size_t>(pass - capture.passNames.begin());
            ++gpuEvents[f][p];
            EXPECT_NEAR(ts, (frame.gpuStartMs + frame.passGpuStartMs[p]) * 1000.0, 1e-6);
            EXPECT_NEAR(dur, frame.passGpuMs[p] * 1000.0, 1e-9);
            gpuStarts[f].push_back(ts);
        }
        EXPECT_EQ(trackNames, (std::map<int, std::string>{{1, "GPU"}, {2, "CPU"}}));
        for (size_t f = 0; f < capture.frames.size(); ++f) {
            EXPECT_EQ(cpuEvents[f], 1) << "frame " << f;
            for (size_t p = 0; p < capture.passNames.size(); ++p)
                EXPECT_EQ(gpuEvents[f][p], 1) << "frame " << f << " pass " << capture.passNames[p];
            EXPECT_TRUE(std::is_sorted(gpuStarts[f].begin(), gpuStarts[f].end())) << "frame " << f;
        }
    }
}

// ---------------------------------------------------------------------------------------

using AtomicFile = ScratchDirectory;

std::string randomBytes(std::mt19937_64& rng, size_t size) {
    std::string bytes(size, '\0');
    for (char& byte : bytes) byte = static_cast<char>(rng() & 0xff);
    return bytes;
}

TEST_F(AtomicFile, ReplacesTheTargetWhole) {
    std::mt19937_64 rng(lw::test::testSeed());
    const fs::path target = directory_ / "report.bin";
    const std::string longer = randomBytes(rng, 100000 + rng() % 900000);
    lw::writeFileAtomically(target, longer);
    EXPECT_EQ(readFile(target), longer);

    const std::string shorter = randomBytes(rng, 1 + rng() % 1000);
    lw::writeFileAtomically(target, shorter);
    EXPECT_EQ(readFile(target), shorter);
    lw::writeFileAtomically(target, "");
    EXPECT_EQ(fs::file_size(target), 0u);
    EXPECT_EQ(directoryEntries(directory_), std::vector<fs::path>{"report.bin"});
}

TEST_F(AtomicFile, FailureUnderARegularFileThrowsNamingThePathAndLeavesNothing) {
    const fs::path plainFile = directory_ / "plain.txt";
    lw::writeFileAtomically(plainFile, "not a directory");
    const fs::path target = plainFile / "report.json";
    const std::string message = errorMessageOf([&] { lw::writeFileAtomically(target, "{}"); });
    EXPECT_NE(message.find("cannot write " + target.string()), std::string::npos) << message;
    EXPECT_NE(message.find("Not a directory"), std::string::npos) << message;
    EXPECT_EQ(directoryEntries(directory_), std::vector<fs::path>{"plain.txt"});
    EXPECT_EQ(readFile(plainFile), "not a directory");
}

TEST_F(AtomicFile, FailureInProcThrowsNamingThePath) {
    const fs::path target = "/proc/lightwarp_report.json";
    const std::string message = errorMessageOf([&] { lw::writeFileAtomically(target, "{}"); });
    EXPECT_NE(message.find(target.string()), std::string::npos) << message;
    EXPECT_FALSE(fs::exists(target));
}

TEST_F(AtomicFile, CallbackGetsASiblingWithTheSameExtensionAndItsFailureRemovesIt) {
    const fs::path target = directory_ / "image.png";
    lw::writeFileAtomically(target, "original");

    fs::path seenTemporary;
    struct WriterFailed {};
    EXPECT_THROW(lw::writeFileAtomically(target,
                                         [&](const fs::path& temporaryPath) {
                                             seenTemporary = temporaryPath;
                                             std::ofstream(temporaryPath) << "half an ima";
                                             throw WriterFailed{};
                                         }),
                 WriterFailed);
    EXPECT_EQ(seenTemporary.parent_path(), directory_);
    EXPECT_EQ(seenTemporary.extension(), ".png");
    EXPECT_NE(seenTemporary, target);
    EXPECT_EQ(readFile(target), "original");
    EXPECT_EQ(directoryEntries(directory_), std::vector<fs::path>{"image.png"});

    lw::writeFileAtomically(target, [](const fs::path& temporaryPath) { std::ofstream(temporaryPath) << "new"; });
    EXPECT_EQ(readFile(target), "new");
    EXPECT_EQ(directoryEntries(directory_), std::vector<fs::path>{"image.png"});
}

TEST_F(AtomicFile, CallbackThatWritesNothingIsAnErrorNamingThePath) {
    const fs::path target = directory_ / "missing.exr";
    const std::string message = errorMessageOf([&] { lw::writeFileAtomically(target, [](const fs::path&) {}); });
    EXPECT_NE(message.find(target.string()), std::string::npos) << message;
    EXPECT_TRUE(directoryEntries(directory_).empty());
}

TEST_F(AtomicFile, EnsureParentDirectoryCreatesMissingDirectories) {
    const fs::path target = directory_ / "a" / "b" / "c" / "report.json";
    lw::ensureParentDirectory(target);
    EXPECT_TRUE(fs::is_directory(target.parent_path()));
    lw::ensureParentDirectory(target);  // already there: nothing to do
    lw::ensureParentDirectory("report.json");

    lw::writeFileAtomically(directory_ / "plain", "x");
    const fs::path blocked = directory_ / "plain" / "sub" / "report.json";
    const std::string message = errorMessageOf([&] { lw::ensureParentDirectory(blocked); });
    EXPECT_NE(message.find(blocked.parent_path().string()), std::string::npos) << message;
}

TEST_F(AtomicFile, WriteJsonAtomicallyWritesParseableJson) {
    std::mt19937_64 rng(lw::test::testSeed());
    const lw::ProfileCapture capture = randomCapture(rng);
    const fs::path target = directory_ / "profile.json";
    lw::writeJsonAtomically(target, lw::toJson(capture));
    EXPECT_EQ(nlohmann::ordered_json::parse(readFile(target)), lw::toJson(capture));

    // A plain (sorted) nlohmann::json converts.
    const nlohmann::json plain = {{"b", 1}, {"a", 2}};
    lw::writeJsonAtomically(target, plain);
    EXPECT_EQ(nlohmann::json::parse(readFile(target)), plain);
    EXPECT_EQ(directoryEntries(directory_), std::vector<fs::path>{"profile.json"});
}

}  // namespace
