// path_csv.hpp — the render plan as a CSV a person (or `aeroeval plot-path`)
// can read: per frame the measured camera path, the intended one and the crop
// room on each axis. Written by begin_render when `path_csv` is set.
#pragma once

#include <string>

#include "aerostab/render_plan.hpp"

namespace aerostab::plugin {

std::string path_csv_text(const RenderPlan& plan, int width, int height, const std::string& smoother);

}  // namespace aerostab::plugin
