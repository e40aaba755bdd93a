// path_report.hpp — compare's camera-path tables (issue 14): per clip, each
// system's residual shake, zoom, real-picture share and output motion (the
// large-mover figure), as Markdown (returned; also in DIR/path_tables.md)
// and DIR/path_tables.csv.
#pragma once

#include "compare/report.hpp"

#include <string>

namespace aeroeval::cli {

std::string writePathTables(const ReportInput& in, Notes& notes);

}  // namespace aeroeval::cli
