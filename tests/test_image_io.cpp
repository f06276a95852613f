// Image loading (limits, conversion to linear RGBA, clamping), writing, lat-long checks
// and the procedural sky.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "gpu_test.hpp"
#include "lightwarp/error.hpp"
#include "lightwarp/image_io.hpp"

namespace fs = std::filesystem;

namespace {

// Fresh inputs every run; the seed is printed so a failure can be replayed.
std::string errorMessageOf(const std::function<void()>& action) {
    try {
        action();
    } catch (const lw::Error& error) {
        return error.what();
    }
    ADD_FAILURE() << "no lw::Error thrown";
    return {};
}

void expectErrorNaming(const fs::path& path, const std::function<void()>& action) {
    const std::string message = errorMessageOf(action);
    EXPECT_NE(message.find(path.string()), std::string::npos) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
}

std::vector<fs::path> directoryEntries(const fs::path& directory) {
    std::vector<fs::path> entries;
    for (const auto& entry : fs::directory_iterator(directory)) entries.push_back(entry.path().filename());
    std::sort(entries.begin(), entries.end());
    return entries;
}

void writeBytes(const fs::path& path, const std::string& bytes) { std::ofstream(path, std::ios::binary) << bytes; }

// The IEC 61966-2-1 decoding, for checking the loader's.
float srgbToLinear(float value) { return value <= 0.04045f ? value / 12.92f : std::pow((value + 0.055f) / 1.055f, 2.4f); }

// A Radiance file with flat (not run-length encoded) scanlines; mantissas of 128 and
// up are what an encoder writes and keep clear of the bytes that mark runs.
struct RgbeImage {
    uint32_t width, height;
    std::vector<uint8_t> rgbe;
};

RgbeImage randomRgbe(std::mt19937_64& rng, uint32_t width, uint32_t height) {
    RgbeImage image{width, height, std::vector<uint8_t>(size_t{width} * height * 4)};
    for (size_t i = 0; i < image.rgbe.size(); ++i)
        image.rgbe[i] = static_cast<uint8_t>(i % 4 == 3 ? 120 + rng() % 20 : 128 + rng() % 128);
    return image;
}

std::string radianceFile(const RgbeImage& image) {
    return "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y " + std::to_string(image.height) + " +X " + std::to_string(image.width) +
           "\n" + std::string(image.rgbe.begin(), image.rgbe.end());
}

class ImageIo : public ::testing::Test {
protected:
    void SetUp() override { directory_ = lw::test::makeTempDir("lightwarp-image-io"); }
    fs::path directory_;
};

// Expands samples of 1 to 4 channels to RGBA the way the loader documents it.
std::array<float, 4> expectedRgba(const float* sample, uint32_t channels, const std::function<float(float)>& color) {
    const bool hasAlpha = channels == 2 || channels == 4;
    const uint32_t colorChannels = hasAlpha ? channels - 1 : channels;
    std::array<float, 4> rgba{};
    for (uint32_t c = 0; c < 3; ++c) rgba[c] = color(sample[colorChannels == 1 ? 0 : c]);
    rgba[3] = hasAlpha ? sample[channels - 1] : 1.0f;
    return rgba;
}

TEST_F(ImageIo, Float32ExrRoundTripsExactly) {
    std::mt19937_64 rng(lw::test::testSeed());
    std::uniform_real_distribution<float> radiance(0.0f, 1000.0f);
    for (uint32_t channels = 1; channels <= 4; ++channels) {
        const uint32_t width = 1 + rng() % 64, height = 1 + rng() % 64;
        std::vector<float> values(size_t{width} * height * channels);
        for (float& value : values) value = radiance(rng);
        const fs::path path = directory_ / "random.exr";
        lw::writeImage(path, width, height, channels, values, lw::ImageEncoding::Float32);

        const lw::ImageRGBA32F image = lw::loadImageRGBA32F(path);
        ASSERT_EQ(image.width, width);
        ASSERT_EQ(image.height, height);
        ASSERT_EQ(image.texels.size(), size_t{width} * height * 4);
        EXPECT_EQ(image.clampedValueCount, 0u);
        for (size_t texel = 0; texel < size_t{width} * height; ++texel) {
            const auto expected = expectedRgba(&values[texel * channels], channels, [](float v) { return v; });
            for (size_t c = 0; c < 4; ++c)
                ASSERT_EQ(image.texels[texel * 4 + c], expected[c]) << channels << " channels, texel " << texel;
        }
    }
}

TEST_F(ImageIo, HalfExrRoundTripsWithinHalfPrecision) {
    std::mt19937_64 rng(lw::test::testSeed());
    // Within the normal half range, where rounding is at most 2^-11 relative.
    std::uniform_real_distribution<float> exponent(-10.0f, 15.0f);
    const uint32_t width = 2 + rng() % 100, height = 1 + rng() % 50;
    std::vector<float> values(size_t{width} * height * 4);
    for (float& value : values) value = std::exp2(exponent(rng));
    const fs::path path = directory_ / "half.exr";
    lw::writeImage(path, width, height, 4, values);

    const lw::ImageRGBA32F image = lw::loadImageRGBA32F(path);
    ASSERT_EQ(image.texels.size(), values.size());
    size_t changed = 0;
    for (size_t i = 0; i < values.size(); ++i) {
        ASSERT_NEAR(image.texels[i], values[i], values[i] * std::exp2(-11.0f)) << "value " << i;
        changed += image.texels[i] != values[i];
    }
    EXPECT_GT(changed, 0u) << "a float file was written instead of half";
}

TEST_F(ImageIo, PngRoundTripsWithinQuantization) {
    std::mt19937_64 rng(lw::test::testSeed());
    // Some values outside [0, 1] and NaN, which the writer clamps (NaN to 0).
    std::uniform_real_distribution<float> display(-0.2f, 1.2f);
    for (uint32_t channels = 1; channels <= 4; ++channels) {
        const uint32_t width = 1 + rng() % 40, height = 1 + rng() % 40;
        std::vector<float> values(size_t{width} * height * channels);
        for (float& value : values) value = rng() % 50 == 0 ? std::nanf("") : display(rng);
        const fs::path path = directory_ / "display.png";
        lw::writeImage(path, width, height, channels, values);

        // What an 8-bit file holds, decoded by the reader: sRGB colour, linear alpha.
        std::vector<float> stored(values.size());
        std::transform(values.begin(), values.end(), stored.begin(), [](float v) {
            const float clamped = std::isnan(v) ? 0.0f : std::min(std::max(v, 0.0f), 1.0f);
            return std::round(clamped * 255.0f) / 255.0f;
        });
        const lw::ImageRGBA32F image = lw::loadImageRGBA32F(path);
        ASSERT_EQ(image.width, width);
        ASSERT_EQ(image.height, height);
        for (size_t texel = 0; texel < size_t{width} * height; ++texel) {
            const auto expected = expectedRgba(&stored[texel * channels], channels, srgbToLinear);
            for (size_t c = 0; c < 4; ++c)
                ASSERT_NEAR(image.texels[texel * 4 + c], expected[c], 1e-6f) << channels << " channels, texel " << texel;
        }
    }
}

TEST_F(ImageIo, Rgba8PngRoundTripsExactly) {
    std::mt19937_64 rng(lw::test::testSeed());
    const uint32_t width = 1 + rng() % 64, height = 1 + rng() % 64;
    std::vector<uint8_t> rgba(size_t{width} * height * 4);
    for (uint8_t& value : rgba) value = static_cast<uint8_t>(rng() & 0xff);
    const fs::path path = directory_ / "frame.png";
    lw::writeImage(path, width, height, rgba);

    const lw::ImageRGBA32F image = lw::loadImageRGBA32F(path);
    ASSERT_EQ(image.texels.size(), rgba.size());
    for (size_t i = 0; i < rgba.size(); ++i) {
        const float stored = static_cast<float>(rgba[i]) / 255.0f;
        ASSERT_NEAR(image.texels[i], i % 4 == 3 ? stored : srgbToLinear(stored), 1e-6f) << "value " << i;
    }
    EXPECT_THROW(lw::writeImage(directory_ / "frame.exr", width, height, rgba), lw::Error);
}

TEST_F(ImageIo, JpegDropsAlphaAndKeepsColourClose) {
    std::mt19937_64 rng(lw::test::testSeed());
    std::uniform_real_distribution<float> display(0.1f, 0.9f);
    const float color[4] = {display(rng), display(rng), display(rng), display(rng)};
    const uint32_t width = 32, height = 16;
    std::vector<float> values(size_t{width} * height * 4);
    for (size_t i = 0; i < values.size(); ++i) values[i] = color[i % 4];
    const fs::path path = directory_ / "frame.jpeg";
    lw::writeImage(path, width, height, 4, values);

    const lw::ImageRGBA32F image = lw::loadImageRGBA32F(path);
    ASSERT_EQ(image.texels.size(), values.size());
    for (size_t i = 0; i < image.texels.size(); i += 4) {
        for (size_t c = 0; c < 3; ++c) ASSERT_NEAR(image.texels[i + c], srgbToLinear(color[c]), 0.02f);
        ASSERT_EQ(image.texels[i + 3], 1.0f);
    }
}

TEST_F(ImageIo, NanNegativeAndInfiniteValuesAreClampedAndCounted) {
    std::mt19937_64 rng(lw::test::testSeed());
    std::uniform_real_distribution<float> radiance(0.0f, 100.0f);
    const float inf = std::numeric_limits<float>::infinity();
    const float specials[] = {std::nanf(""), -1e-6f, -5.0f, -inf, inf};
    const uint32_t width = 16 + rng() % 32, height = 8 + rng() % 16;
    std::vector<float> values(size_t{width} * height * 4);
    std::vector<float> expected(values.size());
    size_t clamped = 0;
    for (size_t i = 0; i < values.size(); ++i) {
        if (rng() % 10 == 0) {
            values[i] = specials[rng() % std::size(specials)];
            expected[i] = values[i] == inf ? 65504.0f : 0.0f;
            ++clamped;
        } else {
            values[i] = expected[i] = radiance(rng);
        }
    }
    const fs::path path = directory_ / "specials.exr";
    lw::writeImage(path, width, height, 4, values, lw::ImageEncoding::Float32);

    const lw::ImageRGBA32F image = lw::loadImageRGBA32F(path);
    EXPECT_EQ(image.clampedValueCount, clamped);
    ASSERT_EQ(image.texels.size(), expected.size());
    for (size_t i = 0; i < expected.size(); ++i) ASSERT_EQ(image.texels[i], expected[i]) << "value " << i;
}

TEST_F(ImageIo, ReadsRadianceFilesTopRowFirst) {
    std::mt19937_64 rng(lw::test::testSeed());
    const RgbeImage rgbe = randomRgbe(rng, 8 + rng() % 60, 1 + rng() % 30);
    const fs::path path = directory_ / "flat.hdr";
    writeBytes(path, radianceFile(rgbe));

    const lw::ImageRGBA32F image = lw::loadImageRGBA32F(path);
    ASSERT_EQ(image.width, rgbe.width);
    ASSERT_EQ(image.height, rgbe.height);
    for (size_t texel = 0; texel < size_t{rgbe.width} * rgbe.height; ++texel) {
        // value = mantissa * 2^(exponent - 136); some decoders add half a mantissa step.
        const float scale = std::ldexp(1.0f, rgbe.rgbe[texel * 4 + 3] - 136);
        for (size_t c = 0; c < 3; ++c)
            ASSERT_NEAR(image.texels[texel * 4 + c], rgbe.rgbe[texel * 4 + c] * scale, 0.5001f * scale) << texel;
        ASSERT_EQ(image.texels[texel * 4 + 3], 1.0f);
    }
}

TEST_F(ImageIo, TruncatedFilesThrowNamingTheFile) {
    std::mt19937_64 rng(lw::test::testSeed());
    const fs::path hdr = directory_ / "truncated.hdr";
    const std::string radiance = radianceFile(randomRgbe(rng, 64, 32));
    writeBytes(hdr, radiance.substr(0, radiance.size() / 2));
    expectErrorNaming(hdr, [&] { lw::loadImageRGBA32F(hdr); });

    const fs::path exr = directory_ / "truncated.exr";
    std::vector<float> values(64 * 32 * 4);
    std::uniform_real_distribution<float> radianceValue(0.0f, 10.0f);
    for (float& value : values) value = radianceValue(rng);
    lw::writeImage(exr, 64, 32, 4, values, lw::ImageEncoding::Float32);
    fs::resize_file(exr, fs::file_size(exr) / 2);
    expectErrorNaming(exr, [&] { lw::loadImageRGBA32F(exr); });

    const fs::path garbage = directory_ / "garbage.png";
    writeBytes(garbage, "\x89PNG\r\n\x1a\n this is no png");
    expectErrorNaming(garbage, [&] { lw::loadImageRGBA32F(garbage); });
    expectErrorNaming(directory_ / "missing.exr", [&] { lw::loadImageRGBA32F(directory_ / "missing.exr"); });
}

TEST_F(ImageIo, OversizedFilesFailTheLimitCheckBeforeReading) {
    // 10^10 declared texels and no pixel data: only a check of the header can fail this
    // cleanly (reading would need 160 GB).
    const fs::path huge = directory_ / "huge.hdr";
    writeBytes(huge, "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 100000 +X 100000\n");
    expectErrorNaming(huge, [&] { lw::loadImageRGBA32F(huge); });
    EXPECT_NE(errorMessageOf([&] { lw::loadImageRGBA32F(huge); }).find("limit"), std::string::npos);

    std::mt19937_64 rng(lw::test::testSeed());
    const uint32_t width = 8 + rng() % 60, height = 1 + rng() % 30;
    const fs::path small = directory_ / "small.hdr";
    writeBytes(small, radianceFile(randomRgbe(rng, width, height)));
    EXPECT_NO_THROW(lw::loadImageRGBA32F(small, {width, height, uint64_t{width} * height}));
    EXPECT_THROW(lw::loadImageRGBA32F(small, {width - 1, height, uint64_t{width} * height}), lw::Error);
    EXPECT_THROW(lw::loadImageRGBA32F(small, {width, height - 1, uint64_t{width} * height}), lw::Error);
    EXPECT_THROW(lw::loadImageRGBA32F(small, {width, height, uint64_t{width} * height - 1}), lw::Error);
}

TEST(RequireLatLong, AcceptsOnlyTwoToOneImages) {
    std::mt19937_64 rng(lw::test::testSeed());
    for (int trial = 0; trial < 20; ++trial) {
        const uint32_t height = 1 + rng() % 4096;
        const uint32_t width = 2 * height + (trial % 2 == 0 ? 0 : 1 + rng() % 100) * (rng() % 2 ? 1 : -1);
        const lw::ImageRGBA32F image{width, height, {}};
        const fs::path path = "maps/env_" + std::to_string(trial) + ".hdr";
        if (width == 2 * height) {
            EXPECT_NO_THROW(lw::requireLatLong(image, path));
        } else {
            expectErrorNaming(path, [&] { lw::requireLatLong(image, path); });
        }
    }
}

TEST(SharedEnvironmentMaps, LoadAsFiniteNonNegativeLatLongMaps) {
    const fs::path directory = fs::path(LIGHTWARP_SOURCE_DIR) / "../shared/assets/env";
    if (!fs::is_directory(directory)) GTEST_SKIP() << directory << " is absent";
    size_t maps = 0;
    for (const auto& entry : fs::directory_iterator(directory)) {
        SCOPED_TRACE(entry.path().string());
        const lw::ImageRGBA32F image = lw::loadImageRGBA32F(entry.path());
        EXPECT_NO_THROW(lw::requireLatLong(image, entry.path()));
        ASSERT_EQ(image.texels.size(), size_t{image.width} * image.height * 4);
        EXPECT_TRUE(std::all_of(image.texels.begin(), image.texels.end(), [](float v) { return std::isfinite(v) && v >= 0.0f; }));
        // Its DWAB compression decodes a few slightly negative texels.
        if (entry.path().filename() == "courtyard.exr") {
            EXPECT_GT(image.clampedValueCount, 0u);
        }
        ++maps;
    }
    EXPECT_GT(maps, 0u);
}

TEST_F(ImageIo, FailedWritesThrowNamingThePathAndLeaveNoFile) {
    const std::vector<float> pixel = {0.5f, 0.5f, 0.5f, 1.0f};
    writeBytes(directory_ / "plain", "a file, not a directory");
    for (const char* name : {"out.png", "out.exr", "out.jpg"}) {
        const fs::path underFile = directory_ / "plain" / name;
        expectErrorNaming(underFile, [&] { lw::writeImage(underFile, 1, 1, 4, pixel); });
        const fs::path inProc = fs::path("/proc") / name;
        expectErrorNaming(inProc, [&] { lw::writeImage(inProc, 1, 1, 4, pixel); });
        EXPECT_FALSE(fs::exists(inProc));
    }
    const fs::path unknown = directory_ / "out.bmp";
    expectErrorNaming(unknown, [&] { lw::writeImage(unknown, 1, 1, 4, pixel); });
    const fs::path wrongSize = directory_ / "out.png";
    expectErrorNaming(wrongSize, [&] { lw::writeImage(wrongSize, 2, 1, 4, pixel); });
    EXPECT_EQ(directoryEntries(directory_), std::vector<fs::path>{"plain"});
}

// ---------------------------------------------------------------------------------------

TEST(ProceduralSky, HasTheDocumentedSunSkyAndGround) {
    std::mt19937_64 rng(lw::test::testSeed());
    // Tall enough that the 2 degree horizon fade spans several rows.
    const uint32_t height = 512 + rng() % 512, width = 2 * height;
    const lw::ImageRGBA32F sky = lw::makeProceduralSky(width, height);
    ASSERT_EQ(sky.width, width);
    ASSERT_EQ(sky.height, height);
    ASSERT_EQ(sky.texels.size(), size_t{width} * height * 4);
    EXPECT_TRUE(
        std::all_of(sky.texels.begin(), sky.texels.end(), [](float v) { return std::isfinite(v) && v > 0.0f && v < 65504.0f; }));
    const auto texel = [&](uint32_t x, uint32_t y) { return &sky.texels[(size_t{y} * width + x) * 4]; };

    // The brightest texel is the sun: 30 degrees up (row height / 3 - 0.5), at column width / 4.
    size_t brightest = 0;
    for (size_t i = 0; i < size_t{width} * height; ++i)
        if (sky.texels[i * 4] > sky.texels[brightest * 4]) brightest = i;
    EXPECT_NEAR(static_cast<double>(brightest % width), width / 4.0 - 0.5, 1.0);
    EXPECT_NEAR(static_cast<double>(brightest / width), height / 3.0 - 0.5, 1.0);
    EXPECT_GT(sky.texels[brightest * 4], 100.0f);

    // Away from the sun (opposite azimuth): blue zenith, paler horizon, darker ground.
    const uint32_t away = 3 * width / 4;
    const float* zenith = texel(away, 0);
    const float* horizon = texel(away, height / 2 - 1);
    const float* ground = texel(away, height - 1);
    EXPECT_GT(zenith[2], 2.0f * zenith[0]);
    EXPECT_GT(horizon[0], zenith[0]);
    for (int c = 0; c < 3; ++c) EXPECT_LT(ground[c], 0.5f * horizon[c]);
    for (uint32_t x = 0; x < width; ++x) EXPECT_EQ(texel(x, height - 1)[3], 1.0f);

    // Smooth: neighbouring rows away from the sun differ by a fraction of the
    // horizon-to-ground contrast (about 0.86 in green).
    for (uint32_t y = 0; y + 1 < height; ++y)
        EXPECT_LT(std::abs(texel(away, y)[1] - texel(away, y + 1)[1]), 0.25f) << "row " << y;
}

TEST(ProceduralSky, RejectsNonLatLongSizes) {
    EXPECT_THROW(lw::makeProceduralSky(0, 0), lw::Error);
    EXPECT_THROW(lw::makeProceduralSky(300, 100), lw::Error);
    EXPECT_NO_THROW(lw::makeProceduralSky(2, 1));
}

}  // namespace
