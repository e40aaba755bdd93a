#include "aeroeval/path_csv.hpp"

#include "aeroeval/number_cell.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <istream>
#include <ostream>
#include <stdexcept>

namespace aeroeval {

std::string pathCsvHeader() {
    std::string h = "frame";
    for (const char* prefix : {"true_h", "intended_h"})
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c) h += "," + std::string(prefix) + char('0' + r) + char('0' + c);
    return h;
}

void writePathCsv(std::ostream& out, const std::vector<Mat3>& truth, const std::vector<Mat3>& intended) {
    if (truth.size() != intended.size()) throw std::invalid_argument("writePathCsv: path lengths differ");
    out << pathCsvHeader() << '\n';
    char buf[64];
    for (size_t k = 0; k < truth.size(); ++k) {
        out << k;
        for (const Mat3* H : {&truth[k], &intended[k]}) {
            const Mat3 h = normalised(*H);
            for (int i = 0; i < 9; ++i) {
                std::snprintf(buf, sizeof buf, ",%.17g", h.val[i]);
                out << buf;
            }
        }
        out << '\n';
    }
}

PathRecord readPathCsv(std::istream& in) {
    std::string line;
    if (!std::getline(in, line)) throw std::runtime_error("path CSV: empty");
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line != pathCsvHeader()) throw std::runtime_error("path CSV: unexpected header line");
    PathRecord rec;
    int lineno = 1;
    while (std::getline(in, line)) {
        ++lineno;
        if (line.empty() || line == "\r") continue;
        std::vector<double> v;
        size_t pos = 0;
        while (true) {  // every cell, also an empty last one ("1,2,")
            const size_t comma = line.find(',', pos);
            const std::string cell = line.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
            if (!parseNumberCell(cell, v.emplace_back(), true))
                throw std::runtime_error("path CSV: bad number on line " + std::to_string(lineno));
            if (comma == std::string::npos) break;
            pos = comma + 1;
        }
        if (v.size() != 19) throw std::runtime_error("path CSV: expected 19 columns on line " + std::to_string(lineno));
        // Compared as doubles: int() of a huge or fractional index is undefined or wrong.
        if (v[0] != double(rec.truth.size()))
            throw std::runtime_error("path CSV: frames out of order on line " + std::to_string(lineno));
        rec.truth.push_back(Mat3(&v[1]));
        rec.intended.push_back(Mat3(&v[10]));
    }
    return rec;
}

}  // namespace aeroeval
