#include "lightwarp/timing_stats.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "lightwarp/error.hpp"

namespace lw {

TimingStats summarize(std::span<const double> samples) {
    if (samples.empty()) throw Error("summarize: no timing samples");
    for (size_t i = 0; i < samples.size(); ++i)
        if (!std::isfinite(samples[i])) throw Error("summarize: sample " + std::to_string(i) + " is not finite");

    std::vector<double> sorted(samples.begin(), samples.end());
    const size_t middle = sorted.size() / 2;
    std::nth_element(sorted.begin(), sorted.begin() + middle, sorted.end());
    double median = sorted[middle];
    if (sorted.size() % 2 == 0) {
        // The lower middle sample is the largest of the half that nth_element left below.
        median = 0.5 * (median + *std::max_element(sorted.begin(), sorted.begin() + middle));
    }

    double sum = 0.0;
    for (double sample : samples) sum += sample;
    const auto [minimum, maximum] = std::minmax_element(samples.begin(), samples.end());
    return {median, sum / static_cast<double>(samples.size()), *minimum, *maximum, samples.size()};
}

LineFit fitLine(std::span<const double> x, std::span<const double> y) {
    if (x.size() != y.size())
        throw Error("fitLine: " + std::to_string(x.size()) + " x values but " + std::to_string(y.size()) + " y values");
    if (x.size() < 2) throw Error("fitLine: needs at least two points");

    const double n = static_cast<double>(x.size());
    double meanX = 0.0, meanY = 0.0;
    for (size_t i = 0; i < x.size(); ++i) {
        meanX += x[i];
        meanY += y[i];
    }
    meanX /= n;
    meanY /= n;
    // Centred sums avoid the cancellation of the textbook sum(x*y) - n*meanX*meanY form.
    double sxx = 0.0, sxy = 0.0, syy = 0.0;
    for (size_t i = 0; i < x.size(); ++i) {
        const double dx = x[i] - meanX, dy = y[i] - meanY;
        sxx += dx * dx;
        sxy += dx * dy;
        syy += dy * dy;
    }
    if (!(sxx > 0.0)) throw Error("fitLine: the x values are all equal or not finite");

    const double slope = sxy / sxx;
    const double r2 = syy > 0.0 ? std::min(1.0, sxy * sxy / (sxx * syy)) : 1.0;
    return {slope, meanY - slope * meanX, r2};
}

}  // namespace lw
