// number_cell.hpp — one number in a cell of a text file (MOT, path CSV),
// read strictly: the whole cell, blanks and a CR around it allowed, is one
// finite number. "1x", "nan", "inf" and "" are malformed, not 1, NaN, infinity
// and a missing value.
#pragma once

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <string>

namespace aeroeval {

// accept_underflow: a value too small for a double (strtod's ERANGE towards
// zero, as the denormals a writer may print) is read as what strtod gives.
inline bool parseNumberCell(const std::string& cell, double& v, bool accept_underflow) {
    size_t a = 0, b = cell.size();
    while (a < b && (cell[a] == ' ' || cell[a] == '\t')) ++a;
    while (b > a && (cell[b - 1] == ' ' || cell[b - 1] == '\t' || cell[b - 1] == '\r')) --b;
    if (a == b) return false;
    const std::string t = cell.substr(a, b - a);
    errno = 0;
    char* end = nullptr;
    v = std::strtod(t.c_str(), &end);  // overflow gives inf
    if (*end != '\0' || !std::isfinite(v)) return false;
    return accept_underflow || errno != ERANGE;
}

}  // namespace aeroeval
