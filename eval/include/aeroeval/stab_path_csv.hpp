// stab_path_csv.hpp — the camera path a stabilizer writes for pass 2
// (aerostab's `-p path_csv=FILE`), read for `aeroeval plot-path` (streams
// only; the CLI opens the file).
//
//   # aerostab path v1 width=640 height=480 zoom=1.0213 smoother=gaussian
//   frame,x,y,angle_deg,scale,x_smooth,...,scale_smooth,x_lo,x_hi,...,scale_lo,scale_hi
//   0,0,0,0,1,...
//
// Lines starting with '#' are comments; the first one's key=value words are
// kept as `meta`. The header names the columns (any order, extra columns
// ignored); per axis A of x, y, angle_deg, scale: A (measured), A_smooth
// (intended) and A_lo, A_hi (the range of the intended value that keeps the
// crop window inside the frame). Cells are finite numbers; a limit may also be
// inf, -inf or nan (no limit: not drawn).
#pragma once

#include <array>
#include <iosfwd>
#include <utility>
#include <string>
#include <vector>

namespace aeroeval {

struct StabPathRow {
    int frame = 0;
    // Per axis (x, y, angle_deg, scale): measured, smooth, lo, hi.
    std::array<std::array<double, 4>, 4> axis{};
};

struct StabPathLog {
    std::vector<std::pair<std::string, std::string>> meta;  // key=value words of the first comment line, in order
    std::vector<StabPathRow> rows;
};

// The axes in file order: "x", "y", "angle_deg", "scale".
extern const char* const kStabPathAxes[4];

// Throws std::runtime_error naming the line on malformed input (no header, a
// missing column, a short line, a cell that is not a number, frames not
// increasing, no rows).
StabPathLog readStabPathCsv(std::istream& in);

}  // namespace aeroeval
