// zoom.hpp — crop-to-fit: the zoom about the frame centre that keeps every
// output pixel inside the warped input frame.
#pragma once

#include <vector>

#include "aerostab/similarity.hpp"

namespace aerostab {

// Smallest zoom z >= 1 such that output = Z(z) * correction(input) shows no
// border; +infinity when no zoom can (the input does not cover the centre).
double required_zoom(const Similarity& correction, int width, int height);

// Whether the crop of `zoom` of the view `intended` lies inside the frame of
// `view` (the camera's): required_zoom of the correction within 1e-9 of it.
// False when no zoom can hide the border (or the maps hold NaN).
bool crop_fits(const Similarity& view, const Similarity& intended, double zoom, int width, int height);

// Zoom about the centre as a Similarity.
inline Similarity zoom_about_centre(double z) { return Similarity{z, 0.0, 0.0, 0.0}; }

}  // namespace aerostab

namespace aerostab {

// How far the intended view may move on each axis of the path signals
// (camera_path.hpp: x, y, angle, log-scale), the other axes held, before the
// crop of `zoom` leaves the frame: offsets [lo <= 0, hi >= 0] from the
// intended value (radians for the angle). NaN when the intended view itself
// shows a border.
struct AxisRange {
    double lo, hi;
};
struct CropRoom {
    AxisRange x, y, angle, log_scale;
};
CropRoom crop_room(const Similarity& view, const Similarity& intended, double zoom, int width, int height);

// The crop of `zoom` as linear constraints on moving `intended` by
// d = (dx, dy, darc): its x, y and its angle as the arc (px) it turns a point
// `arm` px from the centre. Each output corner's input x and y, linearised,
// must stay `margin` px inside the frame: rows[i].a . d <= rows[i].b.
// Exact in dx, dy; in the angle to well under 0.01 px over the room a crop
// leaves (a few px of arc). d = 0 fits when the intended view fits (b >= -margin).
struct CropPolytope {
    struct Row {
        double a[3];
        double b;
    };
    Row rows[16];
};
CropPolytope crop_polytope(const Similarity& view, const Similarity& intended, double zoom, int width, int height,
                           double arm, double margin);

}  // namespace aerostab
