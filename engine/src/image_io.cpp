#include "lightwarp/image_io.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>
#include <memory>
#include <string>

#include <OpenImageIO/imageio.h>
#include <OpenImageIO/strutil.h>

#include "lightwarp/atomic_file.hpp"
#include "lightwarp/error.hpp"

namespace lw {
namespace {

constexpr float kLargestHalf = 65504.0f;

// OpenImageIO errors may span lines; lightwarp errors are one line.
std::string oneLine(std::string text) {
    std::replace(text.begin(), text.end(), '\n', ' ');
    text = std::string(OIIO::Strutil::strip(text));
    return text.empty() ? "unknown OpenImageIO error" : text;
}

[[noreturn]] void throwLoadError(const std::filesystem::path& path, const std::string& reason) {
    throw Error("cannot load " + path.string() + ": " + reason);
}

[[noreturn]] void throwWriteError(const std::filesystem::path& path, const std::string& reason) {
    throw Error("cannot write " + path.string() + ": " + reason);
}

enum class Transfer { Linear, Srgb, Gamma };

Transfer transferOf(const OIIO::ImageSpec& spec) {
    const std::string colorSpace = spec.get_string_attribute("oiio:ColorSpace");
    if (OIIO::Strutil::iequals(colorSpace, "sRGB")) return Transfer::Srgb;
    if (OIIO::Strutil::istarts_with(colorSpace, "GammaCorrected")) return Transfer::Gamma;
    if (OIIO::Strutil::icontains(colorSpace, "linear")) return Transfer::Linear;
    // Integer files that do not name their encoding are display images, hence sRGB.
    return spec.format.is_floating_point() ? Transfer::Linear : Transfer::Srgb;
}

float srgbToLinear(float value) { return value <= 0.04045f ? value / 12.92f : std::pow((value + 0.055f) / 1.055f, 2.4f); }

void checkLimits(const OIIO::ImageSpec& spec, const ImageLoadLimits& limits, const std::filesystem::path& path) {
    const std::string size = std::to_string(spec.width) + " x " + std::to_string(spec.height);
    if (spec.width <= 0 || spec.height <= 0) throwLoadError(path, "empty image (" + size + ")");
    if (spec.depth != 1 || spec.deep) throwLoadError(path, "volume and deep images are not supported");
    if (static_cast<uint64_t>(spec.width) > limits.maxWidth || static_cast<uint64_t>(spec.height) > limits.maxHeight)
        throwLoadError(
            path, size + " exceeds the limit of " + std::to_string(limits.maxWidth) + " x " + std::to_string(limits.maxHeight));
    const uint64_t texels = static_cast<uint64_t>(spec.width) * static_cast<uint64_t>(spec.height);
    if (texels > limits.maxTexels)
        throwLoadError(path, size + " has " + std::to_string(texels) + " texels, more than the limit of " +
                                 std::to_string(limits.maxTexels));
    if (spec.nchannels < 1 || spec.nchannels > 4)
        throwLoadError(path, std::to_string(spec.nchannels) + " channels (1 to 4 are supported)");
}

// Replaces what would poison filtering and fp16 uploads; returns whether it did.
bool sanitize(float& value) {
    if (value >= 0.0f && value <= std::numeric_limits<float>::max()) return false;
    value = value == std::numeric_limits<float>::infinity() ? kLargestHalf : 0.0f;
    return true;
}

enum class FileFormat { Exr, Png, Jpeg };

FileFormat formatOf(const std::filesystem::path& path) {
    const std::string extension = OIIO::Strutil::lower(path.extension().string());
    if (extension == ".exr") return FileFormat::Exr;
    if (extension == ".png") return FileFormat::Png;
    if (extension == ".jpg" || extension == ".jpeg") return FileFormat::Jpeg;
    throwWriteError(path, "unknown image format \"" + path.extension().string() + "\" (use .exr, .png, .jpg or .jpeg)");
}

// A display value in [0, 1] rounded to the sample type's full range.
template <class T>
T quantize(float value) {
    // std::clamp lets NaN through; written as 0.
    const float display = std::isnan(value) ? 0.0f : std::clamp(value, 0.0f, 1.0f);
    return static_cast<T>(std::lround(display * float(std::numeric_limits<T>::max())));
}

void checkImageSize(const std::filesystem::path& path, uint32_t width, uint32_t height, uint32_t channels, size_t valueCount) {
    if (width == 0 || height == 0) throwWriteError(path, "empty image");
    if (channels < 1 || channels > 4) throwWriteError(path, std::to_string(channels) + " channels (1 to 4 are supported)");
    const uint64_t expected = uint64_t{width} * height * channels;
    if (valueCount != expected)
        throwWriteError(path, std::to_string(valueCount) + " values for a " + std::to_string(width) + " x " +
                                  std::to_string(height) + " image of " + std::to_string(channels) + " channels (expected " +
                                  std::to_string(expected) + ")");
}

// data holds width * height pixels of `channels` samples of dataType; a JPEG, which
// has no alpha, stores only the colour channels of each pixel.
OIIO::ImageSpec imageSpec(const std::filesystem::path& path, uint32_t width, uint32_t height, uint32_t channels,
                          OIIO::TypeDesc fileType) {
    const bool hasAlpha = channels == 2 || channels == 4;
    const uint32_t storedChannels = formatOf(path) == FileFormat::Jpeg && hasAlpha ? channels - 1 : channels;
    OIIO::ImageSpec spec(static_cast<int>(width), static_cast<int>(height), static_cast<int>(storedChannels), fileType);
    if (storedChannels <= 2)
        spec.channelnames = storedChannels == 1 ? std::vector<std::string>{"Y"} : std::vector<std::string>{"Y", "A"};
    spec.alpha_channel = storedChannels == 2 || storedChannels == 4 ? static_cast<int>(storedChannels) - 1 : -1;
    // Store the samples as given; OpenImageIO would otherwise divide PNG colour by alpha.
    spec.attribute("oiio:UnassociatedAlpha", 1);
    return spec;
}

void writeWithOiio(const std::filesystem::path& path, uint32_t width, uint32_t height, uint32_t channels, OIIO::TypeDesc dataType,
                   const void* data, OIIO::TypeDesc fileType) {
    const OIIO::ImageSpec spec = imageSpec(path, width, height, channels, fileType);
    const OIIO::stride_t pixelStride = static_cast<OIIO::stride_t>(channels * dataType.size());

    writeFileAtomically(path, [&](const std::filesystem::path& temporaryPath) {
        std::unique_ptr<OIIO::ImageOutput> output = OIIO::ImageOutput::create(temporaryPath.string());
        if (!output) throwWriteError(path, oneLine(OIIO::geterror()));
        if (!output->open(temporaryPath.string(), spec) || !output->write_image(dataType, data, pixelStride) || !output->close())
            throwWriteError(path, oneLine(output->geterror()));
    });
}

// OpenEXR allocates every header attribute at the size the file declares before reading it (a
// few bytes can ask for gigabytes; found by fuzz_environment_map). An attribute's data lies in
// the file, so a size beyond the bytes left is malformed: refused before OpenImageIO opens it.
// Layout: magic, version (bit 12: multi-part, headers until an empty one), then per header
// attributes `name\0 type\0 int32 size, data`, ended by an empty name.
void checkExrHeaders(const std::filesystem::path& path) {
    std::ifstream file(path, std::ios::binary);
    std::array<unsigned char, 8> start{};
    if (!file.read(reinterpret_cast<char*>(start.data()), start.size())) return;  // OpenImageIO reports it
    if (start[0] != 0x76 || start[1] != 0x2f || start[2] != 0x31 || start[3] != 0x01) return;
    std::error_code error;
    const uint64_t fileSize = std::filesystem::file_size(path, error);
    if (error) return;
    const bool multiPart = (start[5] & 0x10) != 0;
    const auto readName = [&](const char* what) {
        std::string name;
        for (char c; file.get(c) && c != '\0';) {
            name += c;
            if (name.size() > 255)
                throwLoadError(path, std::string("malformed OpenEXR header: ") + what + " longer than 255 bytes");
        }
        if (!file) throwLoadError(path, "malformed OpenEXR header: the file ends inside it");
        return name;
    };
    for (bool firstHeader = true;; firstHeader = false) {
        std::string name = readName("an attribute name");
        if (name.empty() && (!multiPart || !firstHeader)) return;  // the end of the (last) header
        for (; !name.empty(); name = readName("an attribute name")) {
            readName("an attribute type");
            std::array<unsigned char, 4> bytes{};
            if (!file.read(reinterpret_cast<char*>(bytes.data()), bytes.size()))
                throwLoadError(path, "malformed OpenEXR header: the file ends inside it");
            const int32_t size = static_cast<int32_t>(uint32_t{bytes[0]} | uint32_t{bytes[1]} << 8 | uint32_t{bytes[2]} << 16 |
                                                      uint32_t{bytes[3]} << 24);
            const uint64_t left = fileSize - static_cast<uint64_t>(file.tellg());
            if (size < 0 || static_cast<uint64_t>(size) > left)
                throwLoadError(path, "malformed OpenEXR header: attribute '" + name + "' declares " + std::to_string(size) +
                                         " bytes, " + std::to_string(left) + " are left in the file");
            file.seekg(size, std::ios::cur);
        }
        if (!multiPart) return;
    }
}

}  // namespace

ImageRGBA32F loadImageRGBA32F(const std::filesystem::path& path, const ImageLoadLimits& limits) {
    // Alpha as stored; OpenImageIO would otherwise multiply PNG colour by it.
    checkExrHeaders(path);
    OIIO::ImageSpec config;
    config.attribute("oiio:UnassociatedAlpha", 1);
    std::unique_ptr<OIIO::ImageInput> input = OIIO::ImageInput::open(path.string(), &config);
    if (!input) throwLoadError(path, oneLine(OIIO::geterror()));
    const OIIO::ImageSpec& spec = input->spec();
    checkLimits(spec, limits, path);

    const auto width = static_cast<uint32_t>(spec.width);
    const auto height = static_cast<uint32_t>(spec.height);
    const auto channels = static_cast<size_t>(spec.nchannels);
    const size_t texelCount = size_t{width} * height;
    std::vector<float> stored(texelCount * channels);
    if (!input->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, stored.data()) || input->has_error())
        throwLoadError(path, oneLine(input->geterror()));

    const Transfer transfer = transferOf(spec);
    const float gamma = spec.get_float_attribute("oiio:Gamma", 2.2f);
    const auto toLinear = [&](float value) {
        switch (transfer) {
            case Transfer::Srgb: return srgbToLinear(value);
            case Transfer::Gamma: return std::pow(std::max(value, 0.0f), gamma);
            case Transfer::Linear: break;
        }
        return value;
    };

    ImageRGBA32F image{width, height, std::vector<float>(texelCount * 4)};
    const bool hasAlpha = channels == 2 || channels == 4;
    const size_t colorChannels = hasAlpha ? channels - 1 : channels;
    for (size_t texel = 0; texel < texelCount; ++texel) {
        const float* source = &stored[texel * channels];
        float* target = &image.texels[texel * 4];
        for (size_t c = 0; c < 3; ++c) target[c] = toLinear(source[colorChannels == 1 ? 0 : c]);
        target[3] = hasAlpha ? source[channels - 1] : 1.0f;
        for (size_t c = 0; c < 4; ++c) image.clampedValueCount += sanitize(target[c]) ? 1 : 0;
    }
    return image;
}

void requireLatLong(const ImageRGBA32F& image, const std::filesystem::path& path) {
    if (image.width != 2 * uint64_t{image.height})
        throw Error(path.string() + " is " + std::to_string(image.width) + " x " + std::to_string(image.height) +
                    ", not a lat-long environment map (width must be twice the height)");
}

void writeImage(const std::filesystem::path& path, uint32_t width, uint32_t height, uint32_t channels,
                std::span<const float> values, ImageEncoding encoding) {
    checkImageSize(path, width, height, channels, values.size());
    if (formatOf(path) == FileFormat::Exr) {
        const OIIO::TypeDesc fileType = encoding == ImageEncoding::Float16 ? OIIO::TypeDesc::HALF : OIIO::TypeDesc::FLOAT;
        writeWithOiio(path, width, height, channels, OIIO::TypeDesc::FLOAT, values.data(), fileType);
        return;
    }
    std::vector<uint8_t> quantized(values.size());
    std::transform(values.begin(), values.end(), quantized.begin(), quantize<uint8_t>);
    writeWithOiio(path, width, height, channels, OIIO::TypeDesc::UINT8, quantized.data(), OIIO::TypeDesc::UINT8);
}

void writeImage(const std::filesystem::path& path, uint32_t width, uint32_t height, std::span<const uint8_t> rgba8) {
    checkImageSize(path, width, height, 4, rgba8.size());
    if (formatOf(path) == FileFormat::Exr) throwWriteError(path, "8-bit data cannot be written as OpenEXR");
    writeWithOiio(path, width, height, 4, OIIO::TypeDesc::UINT8, rgba8.data(), OIIO::TypeDesc::UINT8);
}

void writeImageInBands(const std::filesystem::path& path, uint32_t width, uint32_t height, uint32_t pngBits, uint32_t bandRows,
                       const std::function<void(uint32_t firstRow, uint32_t rows, std::span<float> values)>& fill) {
    checkImageSize(path, width, height, 4, size_t{width} * height * 4);
    const FileFormat format = formatOf(path);
    if (pngBits != 8 && pngBits != 16) throwWriteError(path, std::to_string(pngBits) + "-bit samples (8 or 16)");
    if (pngBits == 16 && format != FileFormat::Png) throwWriteError(path, "16-bit samples need a .png");
    const OIIO::TypeDesc fileType = format == FileFormat::Exr ? OIIO::TypeDesc::FLOAT
                                    : pngBits == 16           ? OIIO::TypeDesc::UINT16
                                                              : OIIO::TypeDesc::UINT8;
    const OIIO::ImageSpec spec = imageSpec(path, width, height, 4, fileType);
    bandRows = std::clamp(bandRows, 1u, height);
    std::vector<float> band(size_t{width} * bandRows * 4);
    std::vector<uint16_t> quantized(fileType == OIIO::TypeDesc::FLOAT ? 0 : band.size());
    writeFileAtomically(path, [&](const std::filesystem::path& temporaryPath) {
        std::unique_ptr<OIIO::ImageOutput> output = OIIO::ImageOutput::create(temporaryPath.string());
        if (!output) throwWriteError(path, oneLine(OIIO::geterror()));
        if (!output->open(temporaryPath.string(), spec)) throwWriteError(path, oneLine(output->geterror()));
        for (uint32_t first = 0; first < height; first += bandRows) {
            const uint32_t rows = std::min(bandRows, height - first);
            const std::span<float> values(band.data(), size_t{width} * rows * 4);
            fill(first, rows, values);
            const void* samples = values.data();
            if (fileType == OIIO::TypeDesc::UINT16) {
                std::transform(values.begin(), values.end(), quantized.begin(), quantize<uint16_t>);
                samples = quantized.data();
            } else if (fileType == OIIO::TypeDesc::UINT8) {
                // The band's bytes in the first half of its uint16 storage.
                auto* bytes = reinterpret_cast<uint8_t*>(quantized.data());
                std::transform(values.begin(), values.end(), bytes, quantize<uint8_t>);
                samples = bytes;
            }
            // Four samples a pixel in memory also where a JPEG stores three.
            const bool written =
                output->write_scanlines(int(first), int(first + rows), 0, fileType, samples, OIIO::stride_t(4 * fileType.size()));
            if (!written) throwWriteError(path, oneLine(output->geterror()));
        }
        if (!output->close()) throwWriteError(path, oneLine(output->geterror()));
    });
}

ImageRGBA32F makeProceduralSky(uint32_t width, uint32_t height) {
    if (height == 0 || width != 2 * uint64_t{height})
        throw Error("procedural sky: " + std::to_string(width) + " x " + std::to_string(height) +
                    " is not a lat-long size (width = 2 * height > 0)");
    constexpr float kPi = 3.14159265358979f;
    constexpr float kDegree = kPi / 180.0f;
    constexpr float kSunElevation = 30.0f * kDegree;
    constexpr float kSunAzimuth = 90.0f * kDegree;  // column width / 4
    constexpr float kSunRadius = 2.5f * kDegree;
    constexpr float kSunRadiance[3] = {400.0f, 380.0f, 340.0f};
    constexpr float kHorizon[3] = {0.90f, 0.95f, 1.00f};
    constexpr float kZenith[3] = {0.12f, 0.30f, 0.80f};
    constexpr float kGround[3] = {0.10f, 0.09f, 0.08f};
    constexpr float kGlow[3] = {3.0f, 2.4f, 1.8f};
    const auto smoothstep = [](float edge0, float edge1, float x) {
        const float t = std::clamp((x - edge0) / (edge1 - edge0), 0.0f, 1.0f);
        return t * t * (3.0f - 2.0f * t);
    };
    const float sun[3] = {std::cos(kSunElevation) * std::cos(kSunAzimuth), std::sin(kSunElevation),
                          std::cos(kSunElevation) * std::sin(kSunAzimuth)};

    ImageRGBA32F sky{width, height, std::vector<float>(size_t{width} * height * 4)};
    for (uint32_t y = 0; y < height; ++y) {
        const float elevation = kPi * (0.5f - (static_cast<float>(y) + 0.5f) / static_cast<float>(height));
        // 1 - (1 - s)^3 rises steeply off the horizon yet has a finite slope there.
        const float zenithWeight = 1.0f - std::pow(1.0f - std::max(std::sin(elevation), 0.0f), 3.0f);
        // The ground fades in over the 2 degrees below the horizon instead of a hard edge.
        const float skyWeight = smoothstep(-2.0f * kDegree, 0.0f, elevation);
        for (uint32_t x = 0; x < width; ++x) {
            const float azimuth = 2.0f * kPi * (static_cast<float>(x) + 0.5f) / static_cast<float>(width);
            const float direction[3] = {std::cos(elevation) * std::cos(azimuth), std::sin(elevation),
                                        std::cos(elevation) * std::sin(azimuth)};
            const float cosToSun = direction[0] * sun[0] + direction[1] * sun[1] + direction[2] * sun[2];
            const float angleToSun = std::acos(std::clamp(cosToSun, -1.0f, 1.0f));
            const float disk = 1.0f - smoothstep(0.8f * kSunRadius, kSunRadius, angleToSun);
            const float glow = std::exp(-angleToSun / 0.15f) * skyWeight;
            float* texel = &sky.texels[(size_t{y} * width + x) * 4];
            for (int c = 0; c < 3; ++c) {
                const float skyColor = kHorizon[c] + (kZenith[c] - kHorizon[c]) * zenithWeight;
                texel[c] = kGround[c] + (skyColor - kGround[c]) * skyWeight + kGlow[c] * glow + kSunRadiance[c] * disk;
            }
            texel[3] = 1.0f;
        }
    }
    return sky;
}

}  // namespace lw
