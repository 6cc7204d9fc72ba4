#include "stats.h"

#include <algorithm>
#include <numeric>

namespace hm::bench {
namespace {
double pct(const std::vector<double>& s, double p) {
    if (s.empty()) return 0;
    const double x = p * double(s.size() - 1);
    const size_t i = size_t(x);
    const double f = x - double(i);
    return i + 1 < s.size() ? s[i] * (1 - f) + s[i + 1] * f : s[i];
}
}  // namespace

Summary summarize(std::vector<double> v) {
    Summary s;
    s.n = v.size();
    if (v.empty()) return s;
    std::sort(v.begin(), v.end());
    s.median = pct(v, 0.5);
    s.p10 = pct(v, 0.1);
    s.p90 = pct(v, 0.9);
    s.mean = std::accumulate(v.begin(), v.end(), 0.0) / double(v.size());
    return s;
}
}  // namespace hm::bench
