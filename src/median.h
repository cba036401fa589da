// The median of timing samples: the CLI's --frames, the error report and the benchmarks quote it,
// since on a shared machine single frames stall at random.
#pragma once
#include <algorithm>
#include <vector>

namespace tessera {

// v must not be empty.
inline double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

}  // namespace tessera
