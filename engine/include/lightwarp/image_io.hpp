#pragma once
// Image files in and out, through OpenImageIO. Loaded images are linear RGBA float;
// environment maps are lat-long (equirectangular): width = 2 * height, row 0 at the zenith.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <span>
#include <vector>

namespace lw {

struct ImageRGBA32F {
    uint32_t width;
    uint32_t height;
    std::vector<float> texels;  // RGBA interleaved, row 0 = top
    // Values the loader replaced: NaN and negatives (including -Inf) became 0, +Inf
    // became 65504 (the largest half float, so the map survives an fp16 upload).
    // Finite values are never changed otherwise. 0 for images not read from a file.
    size_t clampedValueCount = 0;
};

// Checked against the file's header before any pixel memory is allocated.
struct ImageLoadLimits {
    uint32_t maxWidth = 16384;
    uint32_t maxHeight = 16384;
    uint64_t maxTexels = uint64_t{16384} * 8192;  // the largest 16K lat-long: 2 GiB as RGBA32F
};

// Reads anything OpenImageIO reads (.hdr, .exr, .png, .jpg, ...) with 1 to 4 channels:
// gray is copied to RGB, a missing alpha is 1. sRGB-encoded files (by their
// "oiio:ColorSpace", or integer files that do not say) and gamma-encoded ones are
// converted to linear; alpha stays as stored. Throws lw::Error("cannot load <path>: ...")
// for a missing, truncated or corrupt file and for one beyond limits.
ImageRGBA32F loadImageRGBA32F(const std::filesystem::path& path, const ImageLoadLimits& limits = {});

// Throws lw::Error naming path unless image.width == 2 * image.height.
void requireLatLong(const ImageRGBA32F& image, const std::filesystem::path& path);

// The sample type of an .exr; the 8-bit formats ignore it.
enum class ImageEncoding { Float16, Float32 };

// The extension picks the format. .exr stores the values as given (linear radiance).
// .png, .jpg and .jpeg take display values (tone-mapped, sRGB-encoded), clamp them to
// [0, 1] and round to 8 bits; a JPEG drops alpha. channels is 1 to 4 and values holds
// width * height * channels interleaved samples, row 0 = top. Written atomically; throws
// lw::Error naming path for an unknown extension or a failed write.
void writeImage(const std::filesystem::path& path, uint32_t width, uint32_t height, uint32_t channels,
                std::span<const float> values, ImageEncoding encoding = ImageEncoding::Float16);

// 8-bit RGBA (as read back from an R8G8B8A8 image) to a .png, .jpg or .jpeg.
void writeImage(const std::filesystem::path& path, uint32_t width, uint32_t height, std::span<const uint8_t> rgba8);

// A 4-channel image written a band of rows at a time, so that a still larger than memory is
// never held whole: `fill` gets the bands of up to `bandRows` rows top to bottom (firstRow,
// rows, and room for rows * width * 4 samples to fill). .exr stores the samples as float
// (linear radiance); .png and .jpg take display values as writeImage does, rounded to
// `pngBits` bits: 8, or 16 for a .png only. Written atomically; throws lw::Error naming path.
void writeImageInBands(const std::filesystem::path& path, uint32_t width, uint32_t height, uint32_t pngBits, uint32_t bandRows,
                       const std::function<void(uint32_t firstRow, uint32_t rows, std::span<float> values)>& fill);

// An analytic lat-long sky for runs without an environment map, smooth everywhere so it
// needs no filtering: a blue gradient from a pale horizon to the zenith, a darker ground
// that fades in just below the horizon, and a sun disk of 2.5 degrees angular radius
// (radiance about 400, soft-edged, with a glow around it) at 30 degrees elevation and
// the azimuth of column width / 4. Layout as for environment maps: row y is at elevation
// 90 - 180 * (y + 0.5) / height degrees, column x at azimuth 360 * (x + 0.5) / width
// degrees. Throws lw::Error unless width == 2 * height > 0.
ImageRGBA32F makeProceduralSky(uint32_t width, uint32_t height);

}  // namespace lw
