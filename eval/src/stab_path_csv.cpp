#include "aeroeval/stab_path_csv.hpp"

#include "aeroeval/number_cell.hpp"

#include <cmath>
#include <istream>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace aeroeval {

const char* const kStabPathAxes[4] = {"x", "y", "angle_deg", "scale"};

namespace {

std::vector<std::string> splitCells(const std::string& line) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) cells.push_back(c);
    if (!line.empty() && line.back() == ',') cells.push_back("");
    return cells;
}

std::string trimmed(std::string s) {
    while (!s.empty() && (s.back() == '\r' || s.back() == ' ' || s.back() == '\t')) s.pop_back();
    size_t a = 0;
    while (a < s.size() && (s[a] == ' ' || s[a] == '\t')) ++a;
    return s.substr(a);
}

std::vector<std::pair<std::string, std::string>> metaOf(const std::string& comment) {
    std::vector<std::pair<std::string, std::string>> m;
    std::stringstream ss(comment.substr(1));
    std::string w;
    while (ss >> w)
        if (const size_t eq = w.find('='); eq != std::string::npos && eq > 0) m.emplace_back(w.substr(0, eq), w.substr(eq + 1));
    return m;
}

// The column of each of the 16 values (axis-major: measured, smooth, lo, hi) and of "frame".
std::array<int, 17> columnsOf(const std::vector<std::string>& header, int line) {
    std::array<int, 17> col{};
    auto find = [&](const std::string& name) {
        for (size_t i = 0; i < header.size(); ++i)
            if (trimmed(header[i]) == name) return int(i);
        throw std::runtime_error("line " + std::to_string(line) + ": the header has no column '" + name + "'");
    };
    col[16] = find("frame");
    for (int a = 0; a < 4; ++a) {
        const std::string n = kStabPathAxes[a];
        col[4 * a + 0] = find(n);
        col[4 * a + 1] = find(n + "_smooth");
        col[4 * a + 2] = find(n + "_lo");
        col[4 * a + 3] = find(n + "_hi");
    }
    return col;
}

// A limit may be unbounded: inf, -inf, nan read as NaN (not drawn).
bool parseLimit(const std::string& cell, double& v) {
    const std::string t = trimmed(cell);
    if (t == "inf" || t == "-inf" || t == "+inf" || t == "nan" || t == "-nan") {
        v = std::numeric_limits<double>::quiet_NaN();
        return true;
    }
    return parseNumberCell(cell, v, true);
}

StabPathRow rowOf(const std::vector<std::string>& cells, const std::array<int, 17>& col, int line) {
    const std::string where = "line " + std::to_string(line) + ": ";
    StabPathRow r;
    double f = 0;
    if (!parseNumberCell(cells[col[16]], f, false) || f != std::floor(f) || f < 0 || f > 1e9)
        throw std::runtime_error(where + "frame '" + cells[col[16]] + "' is not a frame number");
    r.frame = int(f);
    for (int i = 0; i < 16; ++i) {
        const std::string& c = cells[col[i]];
        double& v = r.axis[i / 4][i % 4];
        const bool ok = (i % 4) >= 2 ? parseLimit(c, v) : parseNumberCell(c, v, true);
        if (!ok) throw std::runtime_error(where + "'" + trimmed(c) + "' is not a number");
    }
    return r;
}

}  // namespace

StabPathLog readStabPathCsv(std::istream& in) {
    StabPathLog log;
    std::string line;
    int n = 0;
    bool first_comment = true;
    std::vector<std::string> header;
    std::array<int, 17> col{};
    while (std::getline(in, line)) {
        ++n;
        if (trimmed(line).empty()) continue;
        if (line[0] == '#') {
            if (first_comment) log.meta = metaOf(line);
            first_comment = false;
            continue;
        }
        const std::vector<std::string> cells = splitCells(line);
        if (header.empty()) {
            header = cells;
            col = columnsOf(header, n);
            continue;
        }
        if (cells.size() < header.size())
            throw std::runtime_error("line " + std::to_string(n) + ": " + std::to_string(cells.size()) +
                                     " cells, the header has " + std::to_string(header.size()));
        const StabPathRow r = rowOf(cells, col, n);
        if (!log.rows.empty() && r.frame <= log.rows.back().frame)
            throw std::runtime_error("line " + std::to_string(n) + ": frame " + std::to_string(r.frame) +
                                     " after frame " + std::to_string(log.rows.back().frame));
        log.rows.push_back(r);
    }
    if (header.empty()) throw std::runtime_error("no header line (frame,x,y,angle_deg,scale,...)");
    if (log.rows.empty()) throw std::runtime_error("no frames after the header");
    return log;
}

}  // namespace aeroeval
