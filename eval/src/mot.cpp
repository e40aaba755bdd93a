#include "aeroeval/mot.hpp"

#include "aeroeval/number_cell.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <istream>
#include <limits>
#include <ostream>
#include <stdexcept>

namespace aeroeval {
namespace {

// An integer field: int(v) of a value outside int's range is undefined.
bool intField(double v, int& out) {
    if (v != std::floor(v) || v < double(std::numeric_limits<int>::min()) || v > double(std::numeric_limits<int>::max()))
        return false;
    out = int(v);
    return true;
}

std::string fmt(double v) {
    // %.2f of a large value has up to 309 integer digits: size the buffer for it.
    char buf[400];
    std::snprintf(buf, sizeof buf, "%.2f", v);
    std::string s = buf;
    // Trim trailing zeros ("12.50" -> "12.5", "3.00" -> "3").
    while (!s.empty() && s.back() == '0') s.pop_back();
    if (!s.empty() && s.back() == '.') s.pop_back();
    if (s == "-0") s = "0";
    return s;
}

}  // namespace

std::vector<MotRow> readMot(std::istream& in, MotKind kind, const std::string& name) {
    std::vector<MotRow> rows;
    std::string line;
    int lineno = 0;
    while (std::getline(in, line)) {
        ++lineno;
        size_t first = line.find_first_not_of(" \t\r");
        if (first == std::string::npos || line[first] == '#') continue;
        std::vector<double> f;
        size_t pos = 0;
        while (true) {
            const size_t c = line.find(',', pos);
            const std::string field = line.substr(pos, c == std::string::npos ? std::string::npos : c - pos);
            double v = 0;
            if (!parseNumberCell(field, v, false))
                throw std::runtime_error(name + ": line " + std::to_string(lineno) + ": field " +
                                         std::to_string(f.size() + 1) + " is not a number ('" + field + "')");
            f.push_back(v);
            if (c == std::string::npos) break;
            pos = c + 1;
        }
        if (f.size() < 6)
            throw std::runtime_error(name + ": line " + std::to_string(lineno) + ": expected at least 6 fields " +
                                     "(frame,id,left,top,width,height), got " + std::to_string(f.size()));
        MotRow r;
        if (!intField(f[0], r.frame) || r.frame < 1)
            throw std::runtime_error(name + ": line " + std::to_string(lineno) + ": frame must be an integer >= 1");
        if (!intField(f[1], r.id))
            throw std::runtime_error(name + ": line " + std::to_string(lineno) + ": id must be an integer");
        if (f[4] < 0 || f[5] < 0)
            throw std::runtime_error(name + ": line " + std::to_string(lineno) + ": negative width or height");
        r.box = cv::Rect2d(f[2], f[3], f[4], f[5]);
        if (kind == MotKind::GroundTruth) {
            r.conf = f.size() > 6 ? (f[6] != 0.0 ? 1.0 : 0.0) : 1.0;
            if (f.size() > 7 && !intField(f[7], r.cls))
                throw std::runtime_error(name + ": line " + std::to_string(lineno) + ": class must be an integer");
            r.visibility = f.size() > 8 ? f[8] : 1.0;
        } else {
            r.conf = f.size() > 6 ? f[6] : 1.0;
        }
        rows.push_back(r);
    }
    if (in.bad()) throw std::runtime_error(name + ": read error");
    return rows;
}

void writeMotGroundTruth(std::ostream& out, const std::vector<MotRow>& rows) {
    for (const MotRow& r : rows)
        out << r.frame << ',' << r.id << ',' << fmt(r.box.x) << ',' << fmt(r.box.y) << ',' << fmt(r.box.width) << ','
            << fmt(r.box.height) << ',' << (r.consider() ? 1 : 0) << ',' << r.cls << ',' << fmt(r.visibility)
            << '\n';
}

void writeMotResults(std::ostream& out, const std::vector<MotRow>& rows) {
    for (const MotRow& r : rows)
        out << r.frame << ',' << r.id << ',' << fmt(r.box.x) << ',' << fmt(r.box.y) << ',' << fmt(r.box.width) << ','
            << fmt(r.box.height) << ',' << fmt(r.conf) << ",-1,-1,-1\n";
}

}  // namespace aeroeval
