// Environment maps: the GPU mip chain against a double-precision 2x2 box reduction of each
// previous level (read back), mean preservation for power-of-two maps, the fp16 upload,
// and the refusal of truncated and non-2:1 files.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>

#include <glm/gtc/packing.hpp>

#include "gpu_test.hpp"
#include "lightwarp/environment_map.hpp"
#include "lightwarp/error.hpp"

namespace lw {
namespace {

namespace fs = std::filesystem;

// One fp16 ulp, relative: a GPU store may round toward zero rather than to nearest.
constexpr double kHalfUlp = 1.0 / 1024.0;

struct Level {
    uint32_t width = 0, height = 0;
    std::vector<double> texels;  // RGBA
    double at(uint32_t x, uint32_t y, int c) const { return texels[(size_t(y) * width + x) * 4 + c]; }
    double mean(int c) const {
        double sum = 0;
        for (size_t i = c; i < texels.size(); i += 4) sum += texels[i];
        return sum / (double(width) * height);
    }
};

// The reference rule: 2x2 box average, sizes halving down, coordinates clamped to the image.
Level boxReduce(const Level& fine) {
    Level coarse{std::max(1u, fine.width / 2), std::max(1u, fine.height / 2), {}};
    coarse.texels.resize(size_t(coarse.width) * coarse.height * 4);
    for (uint32_t y = 0; y < coarse.height; ++y)
        for (uint32_t x = 0; x < coarse.width; ++x)
            for (int c = 0; c < 4; ++c) {
                double sum = 0;
                for (uint32_t b = 0; b < 2; ++b)
                    for (uint32_t a = 0; a < 2; ++a)
                        sum += fine.at(std::min(2 * x + a, fine.width - 1), std::min(2 * y + b, fine.height - 1), c);
                coarse.texels[(size_t(y) * coarse.width + x) * 4 + c] = sum / 4;
            }
    return coarse;
}

// Random radiance over ten stops with some black texels; alpha in [0, 1].
ImageRGBA32F randomMap(std::mt19937& random, uint32_t width, uint32_t height) {
    std::uniform_real_distribution<float> logRadiance(-5.0f, 5.0f), unit(0.0f, 1.0f);
    ImageRGBA32F image{width, height, std::vector<float>(size_t(width) * height * 4)};
    for (size_t i = 0; i < image.texels.size(); ++i)
        image.texels[i] = i % 4 == 3 ? unit(random) : unit(random) < 0.1f ? 0.0f : std::exp(logRadiance(random));
    return image;
}

void expectErrorNaming(const fs::path& file, const std::function<void()>& action) {
    try {
        action();
        ADD_FAILURE() << "no lw::Error for " << file;
    } catch (const Error& error) {
        EXPECT_NE(std::string(error.what()).find(file.string()), std::string::npos) << error.what();
    }
}

class EnvironmentTest : public test::GpuTest {
protected:
    Level readLevel(const EnvironmentMap& map, uint32_t level) {
        const auto halves =
            fromBytes<uint16_t>(readImage(context(), map.image(), VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, level));
        Level result{std::max(1u, map.image().width() >> level), std::max(1u, map.image().height() >> level), {}};
        EXPECT_EQ(halves.size(), size_t(result.width) * result.height * 4);
        for (uint16_t half : halves) result.texels.push_back(glm::unpackHalf1x16(half));
        return result;
    }

    // Every level is the box reduction of the previous one as the GPU stored it, within the
    // rounding of its own fp16 store; returns the levels.
    std::vector<Level> expectBoxChain(const EnvironmentMap& map) {
        EXPECT_EQ(map.mipLevels(), fullMipCount(map.image().width(), map.image().height()));
        std::vector<Level> levels{readLevel(map, 0)};
        for (uint32_t level = 1; level < map.mipLevels(); ++level) {
            const Level expected = boxReduce(levels.back());
            levels.push_back(readLevel(map, level));
            const Level& actual = levels.back();
            EXPECT_EQ(actual.width, expected.width);
            EXPECT_EQ(actual.height, expected.height);
            for (size_t i = 0; i < expected.texels.size(); ++i)
                if (std::abs(actual.texels[i] - expected.texels[i]) > kHalfUlp * expected.texels[i] + 1e-7) {
                    ADD_FAILURE() << map.name() << " mip " << level << " value " << i << ": " << actual.texels[i] << ", expected "
                                  << expected.texels[i];
                    return levels;
                }
        }
        EXPECT_EQ(levels.back().width * levels.back().height, 1u);
        return levels;
    }

    // Power-of-two maps: each level's mean is level 0's, up to one fp16 rounding per level.
    void expectMeansPreserved(const std::vector<Level>& levels) {
        for (int c = 0; c < 4; ++c) {
            const double mean0 = levels[0].mean(c);
            for (size_t level = 1; level < levels.size(); ++level)
                EXPECT_NEAR(levels[level].mean(c), mean0, level * kHalfUlp * mean0 + 1e-7) << "mip " << level << " channel " << c;
        }
    }
};

TEST_F(EnvironmentTest, MipsAreBoxReductionsAndPowerOfTwoMapsKeepTheirMean) {
    std::mt19937 random(test::testSeed());
    ImageRGBA32F pixels = randomMap(random, 64, 32);
    pixels.texels[4] = 1.0e6f;  // beyond fp16: saturates to 65504 instead of becoming infinite
    const EnvironmentMap map(context(), compiler(), pixels, "random 64x32");
    EXPECT_EQ(map.mipLevels(), 7u);
    const std::vector<Level> levels = expectBoxChain(map);
    for (size_t i = 0; i < pixels.texels.size(); ++i)
        ASSERT_NEAR(levels[0].texels[i], std::min(pixels.texels[i], 65504.0f), kHalfUlp * pixels.texels[i] + 1e-7)
            << "level 0 value " << i;
    expectMeansPreserved(levels);
}

TEST_F(EnvironmentTest, OddSizedLevelsFollowTheClampedBoxRule) {
    std::mt19937 random(test::testSeed());
    // 48x24 halves to 6x3, then 3x1 (a row dropped), then 1x1 (a column dropped, the row reused).
    const EnvironmentMap map(context(), compiler(), randomMap(random, 48, 24), "random 48x24");
    EXPECT_EQ(map.mipLevels(), 6u);
    expectBoxChain(map);
    const uint32_t height = std::uniform_int_distribution<uint32_t>(1, 40)(random);
    expectBoxChain(EnvironmentMap(context(), compiler(), randomMap(random, 2 * height, height), "random 2:1"));
}

TEST_F(EnvironmentTest, ProceduralSkyHasAFullChainWithTheSkysMean) {
    const auto sky = EnvironmentMap::proceduralSky(context(), compiler(), 128);
    EXPECT_EQ(sky->image().width(), 128u);
    EXPECT_EQ(sky->image().height(), 64u);
    const std::vector<Level> levels = expectBoxChain(*sky);
    expectMeansPreserved(levels);
}

// Caches of per-map data (the lighting nodes' sampling tables) key on id(): a map made
// after another is freed, even at the same address, must not share its id.
TEST_F(EnvironmentTest, IdsAreNeverReused) {
    std::set<uint64_t> ids;
    for (int i = 0; i < 4; ++i) {
        const auto sky = EnvironmentMap::proceduralSky(context(), compiler(), 16);
        EXPECT_TRUE(ids.insert(sky->id()).second) << "map " << i << " reuses id " << sky->id();
    }
}

TEST_F(EnvironmentTest, RefusesTruncatedAndNonLatLongFiles) {
    const fs::path directory = test::makeTempDir("lightwarp-environment");
    // A flat (not run-length encoded) Radiance file cut in half.
    const fs::path truncated = directory / "truncated.hdr";
    std::string radiance = "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 32 +X 64\n";
    std::mt19937 random(test::testSeed());
    for (int texel = 0; texel < 64 * 32 / 2; ++texel)
        radiance += {char(128 + random() % 128), char(128 + random() % 128), char(128 + random() % 128), char(129)};
    std::ofstream(truncated, std::ios::binary) << radiance;
    expectErrorNaming(truncated, [&] { EnvironmentMap::load(context(), compiler(), truncated); });

    const fs::path square = directory / "square.exr";
    const ImageRGBA32F squarePixels = randomMap(random, 32, 32);
    writeImage(square, 32, 32, 4, squarePixels.texels);
    expectErrorNaming(square, [&] { EnvironmentMap::load(context(), compiler(), square); });
    expectErrorNaming("not lat-long", [&] { EnvironmentMap(context(), compiler(), randomMap(random, 40, 30), "not lat-long"); });
}

TEST_F(EnvironmentTest, SharedAssetMapsLoadWithAFiniteTopMip) {
    const fs::path assets = fs::path(LIGHTWARP_SOURCE_DIR) / "../shared/assets/env";
    if (!fs::is_directory(assets)) GTEST_SKIP() << "no shared assets at " << assets;
    for (const fs::directory_entry& entry : fs::directory_iterator(assets)) {
        SCOPED_TRACE(entry.path().string());
        const auto map = EnvironmentMap::load(context(), compiler(), entry.path());
        EXPECT_EQ(map->mipLevels(), fullMipCount(map->pixels().width, map->pixels().height));
        const Level top = readLevel(*map, map->mipLevels() - 1);
        for (double value : top.texels) EXPECT_TRUE(std::isfinite(value) && value >= 0) << value;
    }
}

}  // namespace
}  // namespace lw
