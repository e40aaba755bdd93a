#include "aerostab/robust_statistics.hpp"

#include <algorithm>
#include <cmath>

namespace aerostab {

double median_of(std::vector<double>& v) {
    if (v.empty()) return 0.0;
    const size_t h = v.size() / 2;
    std::nth_element(v.begin(), v.begin() + h, v.end());
    double m = v[h];
    if (v.size() % 2 == 0) m = 0.5 * (m + *std::max_element(v.begin(), v.begin() + h));
    return m;
}

double robust_level(std::vector<double>& v, double k) {
    const double med = median_of(v);
    for (double& x : v) x = std::fabs(x - med);
    return med + k * 1.4826 * median_of(v);
}

}  // namespace aerostab
