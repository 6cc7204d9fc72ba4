#pragma once
#include <cstddef>
#include <vector>

namespace hm::bench {
struct Summary {
    double median = 0, p10 = 0, p90 = 0, mean = 0;
    std::size_t n = 0;
};
// Percentiles by linear interpolation between order statistics.
Summary summarize(std::vector<double> v);
}  // namespace hm::bench
