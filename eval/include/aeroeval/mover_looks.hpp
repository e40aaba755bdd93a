// mover_looks.hpp — how the movers look, shared by the planar movers
// (movers.cpp) and the scenes with depth (world3d.cpp): car paints with
// rough real-world frequencies, clothes, a car's body size.
#pragma once

#include "aeroeval/movers.hpp"
#include "aeroeval/rng.hpp"

#include <opencv2/core.hpp>

namespace aeroeval {

// A car colour (BGR), one draw.
cv::Vec3f carPaint(Rng& rng);
// A person's clothes colour (BGR), one draw.
cv::Vec3f clothesColour(Rng& rng);
// A car's length (len_lo..len_hi output px), width (0.40-0.47 of it) and
// paint, in world units at view scale s0: three draws in that order.
void carBody(SceneObject& o, double len_lo, double len_hi, double s0, Rng& rng);

}  // namespace aeroeval
