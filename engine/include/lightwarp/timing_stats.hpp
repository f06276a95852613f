#pragma once
// Summaries of repeated timing measurements, and the straight-line fit used to check
// how a cost scales (for example GPU time against pixel count).
#include <cstddef>
#include <span>

namespace lw {

struct TimingStats {
    double median;  // of an even count: the mean of the two middle samples
    double mean;
    double min;
    double max;
    size_t count;
};

// Throws lw::Error when samples is empty or holds a non-finite value.
TimingStats summarize(std::span<const double> samples);

// y ~ slope * x + intercept. r2 is the coefficient of determination: 1 when the points
// are collinear (a horizontal line included), near 0 when y does not depend on x.
struct LineFit {
    double slope;
    double intercept;
    double r2;
};

// Least squares. Throws lw::Error when the spans differ in length, hold fewer than two
// points, or all x are equal (no slope is defined).
LineFit fitLine(std::span<const double> x, std::span<const double> y);

}  // namespace lw
