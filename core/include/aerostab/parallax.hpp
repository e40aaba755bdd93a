// parallax.hpp — the static-world test that survives parallax (plane plus
// parallax, Irani and Anandan 1998; Kang et al., ICCV 2005).
//
// After the dominant plane (the ground) is registered between two frames by a
// homography H, a static point p seen again at p' satisfies
//     p' ~ H p + gamma * e'
// where e' is the epipole (the image of the other camera centre) and gamma
// depends only on the point's height over the plane. So the residual
// p' - H p of every static point lies on the line through H p and e': that
// line is the point's epipolar line. Static structure at any height (roofs,
// trees, poles) moves *along* it; an object that moves over the ground leaves
// it. The test is the distance of p' from that line (the "across" part of the
// residual); the "along" part is parallax and is allowed.
//
// fit_epipole finds e' (2 degrees of freedom, given H) from the residuals of
// background points by RANSAC over pairs of residual lines and a least-squares
// refit on the inliers. Deterministic: its sampling is seeded.
// Pixel coordinates of the frame the residuals end in. Reasoning and figures:
// docs/moving_objects.md, "Parallax".
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

namespace aerostab {

// The frame's grid of kFrameCells x kFrameCells cells (the spread of a fit's
// support; the cell thresholds of residual_scoring): the cell of q, row-major.
constexpr int kFrameCells = 4;
int frame_cell(cv::Point2d q, cv::Size frame);

struct EpipoleFit {
    bool ok = false;      // a common epipole explains the residuals (parallax is present)
    bool tried = false;   // enough significant residuals to look for one (so !ok: unexplained)
    cv::Vec3d e{0, 0, 0};  // homogeneous, pixel coordinates; e[2] ~ 0 when at infinity
    int significant = 0;  // points with a residual above `min_residual`
    int support = 0;      // of those, points within `tolerance` of their epipolar line
    bool coherent = false;  // the support moves alike (one large mover, not parallax)
    int cells = 0;        // 4 x 4 grid cells the support covers (the significant points must cover min_cells too)
    // fit_fundamental: the two views' fundamental matrix (the epipolar line of
    // a warped point w is F w; e is its epipole in the current frame).
    bool general = false;
    cv::Matx33d F = cv::Matx33d::zeros();
};

struct EpipoleParams {
    double min_residual = 1.0;  // px: smaller residuals carry no direction
    // A supporting point lies within tolerance + angle_tolerance x |along| of
    // its epipolar line (the epipole's own error turns long residuals).
    double tolerance = 0.6;        // px
    double angle_tolerance = 0.1;  // ~6 degrees
    int iterations = 150;
    // Parallax is only declared when the structure explains itself: enough
    // significant points, most of them agreeing, spread over the frame (the
    // movers of a flat scene are a few clusters; structure is everywhere).
    int min_significant = 16;
    double min_significant_share = 0.12;  // of all points offered
    double min_support_share = 0.6;       // of the significant ones
    int min_cells = 8;                    // of 16
    // A support of which max_coherent_share moves alike (within coherent_floor
    // px or coherent_tolerance x the median residual of the median residual)
    // is one object in motion, not parallax.
    double max_coherent_share = 0.5;
    double coherent_floor = 0.3;
    double coherent_tolerance = 0.15;
    // fit_fundamental's RANSAC: largest distance from the epipolar line (px)
    // of a point that supports F; 0 switches the fallback off.
    double fundamental_threshold = 1.0;
    // px: floor of the residual threshold in a window tested against F. Its
    // 7 degrees of freedom fit most static points to a few hundredths of a
    // pixel but leave a longer tail than the epipole's test, which the
    // ordinary floor (0.8) lets through (docs/moving_objects.md, "Parallax").
    double fundamental_min_test = 1.5;
    // classify_patch_motion: a displacement is one a static point could have
    // within patch_tolerance px + angle_tolerance x |along| of its epipolar
    // line; it explains the patch when its cost is within patch_cost_ratio x
    // the best displacement's + patch_cost_floor (grey levels squared: the
    // noise of a match).
    double patch_tolerance = 1.0;
    double patch_cost_ratio = 1.25;
    double patch_cost_floor = 4.0;
};

// warped[i] = H p_i, cur[i] = p'_i; `use` selects the points to fit from
// (empty = all). `frame` is the frame size (for the spread test).
EpipoleFit fit_epipole(const std::vector<cv::Point2d>& warped, const std::vector<cv::Point2d>& cur,
                       const std::vector<uint8_t>& use, cv::Size frame, const EpipoleParams& p);

// Where the registration itself is off (a camera that turns as it orbits, a
// similarity that leaves the ground's perspective), residuals of static points
// no longer meet in one epipole, but the two views still have a fundamental
// matrix: fitted by RANSAC (OpenCV, fixed seed) to all the points offered, it
// explains the significant residuals or not by the same rules as fit_epipole.
EpipoleFit fit_fundamental(const std::vector<cv::Point2d>& warped, const std::vector<cv::Point2d>& cur, cv::Size frame,
                           const EpipoleParams& p);

// The residual cur - warped split into its part along the epipolar line
// (static parallax) and its distance across it (motion over the ground).
struct ParallaxSplit {
    double along = 0.0;
    double across = 0.0;
};
ParallaxSplit split_residual(const cv::Vec3d& e, cv::Point2d warped, cv::Point2d cur);
// The same against a fit: its epipole, or (general) its fundamental matrix.
ParallaxSplit split_residual(const EpipoleFit& f, cv::Point2d warped, cv::Point2d cur);

// How a patch of the current frame moved against the ground's registration
// (costs: mean squared differences per displacement, around `at`: FrameHistory::patch_motion): `parallax` when a
// displacement a static point there could have (along its epipolar line
// through f.e, and with sign != 0 on the side of the background's parallax,
// +1 towards the epipole) explains it about as well as the best displacement
// does; `motion` when only one across the line does (each displacement taken
// less `ring_shift`, the surroundings' own); `unknown` when the
// patch has too little texture for its displacement to tell. The frame
// difference alone cannot tell raised structure from a mover: this can, for
// all but the movers that travel along their epipolar line.
enum class PatchMotion { parallax, motion, unknown };
PatchMotion classify_patch_motion(const EpipoleFit& f, int sign, cv::Point2d at, const cv::Mat& costs, int radius,
                                  const EpipoleParams& p, cv::Point2d ring_shift = {0, 0});

}  // namespace aerostab
