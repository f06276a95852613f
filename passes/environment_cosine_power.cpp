#include "lightwarp/environment_cosine_power.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <numbers>
#include <string>
#include <thread>
#include <vector>

#include <glm/gtc/packing.hpp>

#include "lightwarp/environment_lights.hpp"
#include "lightwarp/environment_sampling.hpp"
#include "lightwarp/error.hpp"

namespace lw {

namespace {

using Spectrum = std::vector<std::complex<double>>;

// The discrete Fourier transform of one size (a power of 2), radix 2 in place, its twiddles
// tabulated once (each from sin and cos: the recurrence would accumulate rounding).
class FourierTransform {
public:
    explicit FourierTransform(uint32_t size) : size_(size), twiddles_(size / 2) {
        for (uint32_t k = 0; k < size / 2; ++k) twiddles_[k] = std::polar(1.0, -2.0 * std::numbers::pi * k / size);
    }
    // X[f] = sum_x x[x] e^(-2 pi i f x / N).
    void forward(Spectrum& values) const { transform(values, false); }
    // x[x] = sum_f X[f] e^(2 pi i f x / N): N times the inverse.
    void inverse(Spectrum& values) const { transform(values, true); }

private:
    void transform(Spectrum& values, bool inverse) const {
        for (uint32_t i = 1, j = 0; i < size_; ++i) {  // bit-reversed order
            uint32_t bit = size_ >> 1;
            for (; j & bit; bit >>= 1) j ^= bit;
            j |= bit;
            if (i < j) std::swap(values[i], values[j]);
        }
        for (uint32_t length = 2; length <= size_; length *= 2) {
            const uint32_t stride = size_ / length;
            for (uint32_t begin = 0; begin < size_; begin += length)
                for (uint32_t k = 0; k < length / 2; ++k) {
                    const std::complex<double> twiddle = inverse ? std::conj(twiddles_[k * stride]) : twiddles_[k * stride];
                    const std::complex<double> odd = twiddle * values[begin + k + length / 2];
                    values[begin + k + length / 2] = values[begin + k] - odd;
                    values[begin + k] += odd;
                }
        }
    }
    uint32_t size_;
    std::vector<std::complex<double>> twiddles_;
};

// x^n by squaring (n >= 1): exact to a few ulps, and much cheaper than pow.
double integerPower(double x, int n) {
    double result = 1.0;
    for (; n > 0; n >>= 1, x *= x)
        if (n & 1) result *= x;
    return result;
}

}  // namespace

uint32_t cosinePowerGridHeight(int exponent) {
    if (exponent <= 1) return 64;
    uint32_t height = 128;
    while (double(height) < 16.0 * std::sqrt(double(exponent))) height *= 2;
    return height;
}

ImageRGBA32F environmentCosinePower(const ImageRGBA32F& map, int exponent) {
    requireLatLong(map, "environmentCosinePower");
    if (exponent < 1 || exponent > kMaxCosinePowerExponent)
        throw Error("environmentCosinePower: exponent " + std::to_string(exponent) + " is outside 1.." +
                    std::to_string(kMaxCosinePowerExponent));
    const uint32_t height = cosinePowerGridHeight(exponent), width = 2 * height;
    constexpr double pi = std::numbers::pi;
    // Taps below this share of the kernel's peak are left out (their sum is below 1e-7 of the total).
    const double smallest = 1e-7;
    // The input grid: the map's bilinear lookups averaged over each cell.
    const MipChain sampler({map});
    const uint32_t k = std::max(4u, (map.height + height - 1) / height);
    std::vector<glm::dvec3> cells(size_t(width) * height);
    for (uint32_t y = 0; y < height; ++y)
        for (uint32_t x = 0; x < width; ++x) {
            glm::dvec3 sum(0.0);
            for (uint32_t j = 0; j < k; ++j)
                for (uint32_t i = 0; i < k; ++i)
                    sum += sampler.bilinear(0, {(x + (i + 0.5) / k) / width, (y + (j + 0.5) / k) / height});
            cells[size_t(y) * width + x] = sum / double(k * k);
        }
    std::vector<double> sinTheta(height), cosTheta(height), solidAngle(height), cosPhi(width);
    for (uint32_t y = 0; y < height; ++y) {
        sinTheta[y] = std::sin(pi * (y + 0.5) / height);
        cosTheta[y] = std::cos(pi * (y + 0.5) / height);
        solidAngle[y] = latLongTexelSolidAngle(width, height, y);
    }
    for (uint32_t dx = 0; dx < width; ++dx) cosPhi[dx] = std::cos(2.0 * pi * dx / width);
    // Between an output row and an input row the kernel depends only on the column offset, so each
    // pair of rows is a circular convolution along the row: a product of spectra. The kernel rows
    // are real and even in the offset, so their spectra are real: two of them share one complex
    // FFT (real part, imaginary part), and so do two channels of an output row's inverse.
    const FourierTransform fourier(width);
    std::vector<std::array<Spectrum, 3>> cellSpectra(height);
    for (uint32_t y = 0; y < height; ++y)
        for (int c = 0; c < 3; ++c) {
            Spectrum& spectrum = cellSpectra[y][c];
            spectrum.resize(width);
            for (uint32_t x = 0; x < width; ++x) spectrum[x] = cells[size_t(y) * width + x][c];
            fourier.forward(spectrum);
        }
    std::vector<glm::dvec3> out(size_t(width) * height);
    // Output row yo: the kernel rows of every input row the lobe reaches, their spectra, the sum of
    // their products with the cells' spectra, and its inverse.
    const auto filterRow = [&](uint32_t yo, std::vector<std::vector<double>>& kernels, Spectrum& packed,
                               std::array<Spectrum, 3>& sum) {
        double total = 0.0;
        std::vector<uint32_t> rows;
        for (uint32_t yi = 0; yi < height; ++yi) {
            // The kernel peaks at offset 0, at cos(theta_o - theta_i).
            if (integerPower(cosTheta[yo] * cosTheta[yi] + sinTheta[yo] * sinTheta[yi], exponent) < smallest) continue;
            std::vector<double>& kernel = kernels[rows.size()];
            for (uint32_t dx = 0; dx < width; ++dx) {
                const double c = cosTheta[yo] * cosTheta[yi] + sinTheta[yo] * sinTheta[yi] * cosPhi[dx];
                const double value = c > 0.0 ? integerPower(c, exponent) : 0.0;
                kernel[dx] = value < smallest ? 0.0 : value * solidAngle[yi];
                total += kernel[dx];
            }
            rows.push_back(yi);
        }
        for (Spectrum& channel : sum) channel.assign(width, 0.0);
        for (size_t r = 0; r < rows.size(); r += 2) {
            const bool pair = r + 1 < rows.size();
            for (uint32_t dx = 0; dx < width; ++dx) packed[dx] = {kernels[r][dx], pair ? kernels[r + 1][dx] : 0.0};
            fourier.forward(packed);
            for (size_t k = 0; k < (pair ? 2u : 1u); ++k) {
                const std::array<Spectrum, 3>& cellsOfRow = cellSpectra[rows[r + k]];
                for (uint32_t f = 0; f < width; ++f) {
                    const double gain = k == 0 ? packed[f].real() : packed[f].imag();
                    for (int c = 0; c < 3; ++c) sum[c][f] += gain * cellsOfRow[c][f];
                }
            }
        }
        // Each channel's sum is the spectrum of a real row: channels 0 and 1 share one inverse.
        for (uint32_t f = 0; f < width; ++f) sum[0][f] += std::complex<double>(0.0, 1.0) * sum[1][f];
        fourier.inverse(sum[0]);
        fourier.inverse(sum[2]);
        const double scale = 1.0 / (total * width);
        for (uint32_t x = 0; x < width; ++x)
            out[size_t(yo) * width + x] = glm::dvec3(sum[0][x].real(), sum[0][x].imag(), sum[2][x].real()) * scale;
    };
    const uint32_t threadCount = std::clamp(std::thread::hardware_concurrency(), 1u, 8u);
    {
        std::vector<std::jthread> threads;  // joined on leaving the scope, also if starting one throws
        for (uint32_t t = 0; t < threadCount; ++t)
            threads.emplace_back([&, t] {
                std::vector<std::vector<double>> kernels(height, std::vector<double>(width));
                Spectrum packed(width);
                std::array<Spectrum, 3> sum;
                for (uint32_t yo = t; yo < height; yo += threadCount) filterRow(yo, kernels, packed, sum);
            });
    }
    ImageRGBA32F filtered{width, height, std::vector<float>(size_t(width) * height * 4, 1.0f), 0};
    for (size_t i = 0; i < out.size(); ++i)
        for (int c = 0; c < 3; ++c)  // rounded to the GPU's half floats: the CPU twin reads what the GPU does
            filtered.texels[i * 4 + c] = glm::unpackHalf1x16(glm::packHalf1x16(static_cast<float>(out[i][c])));
    return filtered;
}

}  // namespace lw
