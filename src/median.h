// The median of timing samples, and their spread: the CLI's --frames, the error report and the
// benchmarks quote it, since on a shared machine single frames stall at random.
#pragma once
#include <algorithm>
#include <cmath>
#include <vector>

namespace tessera {

// v must not be empty.
inline double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

// The q-quantile (q in [0, 1]) of v, interpolated linearly between the two nearest order statistics
// (position q (n - 1) in the sorted samples: R's and NumPy's default). v must not be empty.
inline double quantile(std::vector<double> v, double q) {
    std::sort(v.begin(), v.end());
    const double position = std::clamp(q, 0.0, 1.0) * double(v.size() - 1);
    const size_t below = size_t(std::floor(position));
    const size_t above = std::min(below + 1, v.size() - 1);
    return v[below] + (position - double(below)) * (v[above] - v[below]);
}

// The median and the interquartile range (q1 to q3): where the middle half of the samples lie.
struct Quartiles {
    double q1 = 0, median = 0, q3 = 0;
};

// v must not be empty.
inline Quartiles quartiles(const std::vector<double>& v) { return {quantile(v, 0.25), median(v), quantile(v, 0.75)}; }

}  // namespace tessera
