// robust_statistics.hpp — the robust levels the detector thresholds with.
#pragma once

#include <vector>

namespace aerostab {

// Median of v (v is reordered; 0 when empty).
double median_of(std::vector<double>& v);

// median + k * 1.4826 * MAD of v (v is reordered).
double robust_level(std::vector<double>& v, double k);

}  // namespace aerostab
