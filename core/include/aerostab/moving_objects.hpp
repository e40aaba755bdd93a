// moving_objects.hpp — moving-object detection from the stabilizer's own
// matched keypoints (paper §4.2), and the same detector run on already
// stabilized frames (the paper's §5.3.1 baseline).
//
// Per frame k, with the matches k-1 -> k and the estimated global motion M_k
// (all in analysis pixels):
//
// 1. Residual motion (residual_scoring.hpp). Every matched keypoint carries a short chain of its
//    earlier positions, each carried into frame k by the global motions. The
//    residual over l frames is e_l = p_k - M_{k-l -> k}(p_{k-l}): what is left
//    of the keypoint's motion once the camera's is removed.
//
// 2. Candidates: keypoints whose residual exceeds an adaptive per-frame
//    threshold. Two rules (MovingObjectParams::rule):
//    * "mean" — the paper's: T_k = mean over all matches of |e_1| (the mean
//      match distance after compensation); candidate when |e_1| > T_k.
//    * "robust" (default) — robust statistics of the background: for each
//      window l in {1, 2, 4, ..., chain_frames} the threshold is
//        T_l = max(min_residual, median + robust_k * 1.4826 * MAD)
//      of |e_l| over the RANSAC inliers whose chain is at least l long
//      (skipped with fewer than min_stat_samples such chains); a keypoint is a
//      candidate when |e_l| > T_l for some l. Noise does not grow with l,
//      motion does: a person walking 0.3 px/frame is invisible in one frame
//      (|e_1| ~ noise) but 2.4 px away after 8. Measured comparison: see the
//      tests (test_moving_objects.cpp) and the closing note of issue 4.
//    The window must also be steady: at every doubling j -> 2j <= l, the
//    newer half e_j and the older half e_2j - e_j agree per frame within
//    2 T_j + consistency_ratio of their size (a mismatch anywhere in the
//    chain is a jump in one half and fails), and e_l / l <= max_speed.
//    A candidate's velocity is e_l / l of its longest steady window.
//
// 3. Regions (region_building.hpp): candidates are clustered (region_clustering.hpp); a cluster
//    with >= min_points candidates, or one candidate steady over a window of
//    >= single_point_frames scoring >= single_point_score times its
//    threshold (small objects often have one keypoint) and confirmed by the
//    frame difference (step 4), is a region. Its box is the
//    union of squares of side keypoint_extent * keypoint size around its
//    points. Regions smaller than refine_max_size are refined with the
//    motion-compensated frame difference (below).
//
// 4. Frame difference (frame_difference.hpp). Frames k-L and k-2L are warped into frame k with the
//    composed global motions; D = min(|I_k - I_{k-L}|, |I_k - I_{k-2L}|) is
//    large where frame k differs from *both* references, i.e. on the object's
//    current position and not on its "ghosts". L = the frames the region needs
//    to move twice its own size (from its velocity), 2 <= L <= diff_max_lag.
//    D is thresholded at max(diff_min_level, median + diff_k * 1.4826 * MAD)
//    of D in the ring around the region, closed 3x3; the components touching
//    the region give the refined box. The same search runs around the
//    prediction of every track that got no keypoint region this frame, so
//    tracks of small or slow objects survive frames without matched
//    keypoints.
//
// 5. Tracking: kalman_tracker.hpp.
//
// 6. Integration with the camera estimate (Analyzer, through
//    motion_exclusion.hpp): before RANSAC of frame
//    k, the matches whose previous keypoint was a candidate in frame k-1, or
//    lies in a box of a live track (the remembered object regions, grown by
//    memory_margin), are left out; after RANSAC the candidates of frame k are
//    left out too and the motion is re-fitted (least squares). If fewer than
//    min_background_share of the matches would remain, nothing is left out.
//
// Boxes are in analysis pixels with the "edge" convention (pixel i spans
// [i, i+1)); the Analyzer scales them to input-frame pixels.
#pragma once

#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "aerostab/feature_detector.hpp"
#include "aerostab/frame_difference.hpp"
#include "aerostab/kalman_tracker.hpp"
#include "aerostab/matcher.hpp"
#include "aerostab/parallax.hpp"
#include "aerostab/region_clustering.hpp"
#include "aerostab/residual_scoring.hpp"
#include "aerostab/similarity.hpp"

namespace aerostab {

struct MovingObjectParams {
    std::string rule = "robust";   // "robust" | "mean" (the paper's)
    double robust_k = 4.0;
    double min_residual = 0.8;     // analysis px, floor of the robust threshold
    int chain_frames = 8;          // longest residual window (1 = single frame)
    int min_stat_samples = 12;
    // Static points of one cell of a 4 x 4 grid needed for its own threshold
    // (residual_scoring.cpp; 0: one threshold per window).
    int cell_min_samples = 24;
    double noise_size_ref = 4.0;   // keypoint size (analysis px) above which residual noise grows as sqrt(size)
    double consistency_ratio = 0.4;  // steadiness test of the windows (robust rule)
    double max_speed = 16.0;       // analysis px/frame; faster "motion" is a mismatch
    ClusterParams cluster;
    int min_points = 2;
    // A lone candidate makes a region only when it has been steady over a
    // window of at least single_point_frames and scores this much.
    double single_point_score = 1.5;
    int single_point_frames = 4;
    double keypoint_extent = 0.5;
    double min_box = 3.0;          // analysis px, smallest box side
    double merge_gap = 2.0;        // regions closer than this (analysis px), moving alike, are merged
    // Fragments of one large object: regions moving alike (velocities within
    // half the clustering tolerance) merge across a gap of up to
    // fragment_gap_ratio x the larger region's longer side, at most fragment_gap_max.
    double fragment_gap_ratio = 1.0;
    double fragment_gap_max = 48.0;   // analysis px
    // Frame difference
    bool refine = true;
    double refine_max_size = 48.0; // analysis px
    int diff_max_lag = 40;         // frames
    double diff_k = 5.0;
    double diff_min_level = 10.0;  // grey levels
    int diff_min_area = 3;         // analysis px^2
    bool track_search = true;      // frame-difference search around unmatched confirmed tracks ...
    int search_frames = 60;        // ... for at most this many frames without keypoint support
    // Full-frame scan: small movers that have no moving keypoint at all (a
    // 3-5 px person often has none). D = min(|I_k - I_{k-L}|, |I_k - I_{k-2L}|)
    // over the whole frame (L = scan_lag), thresholded at
    // max(diff_min_level, median + diff_k * 1.4826 * MAD of D) + scan_edge * |grad I_k|
    // (registration error shows at edges); components of diff_min_area ..
    // scan_max_area px whose box is at most scan_max_side, away from every
    // region and track, are detections without keypoints.
    bool scan = true;
    int scan_lag = 10;             // frames
    double scan_edge = 0.35;       // grey levels per grey level/px of gradient
    int scan_max_area = 60;        // analysis px^2
    double scan_max_side = 12.0;   // analysis px
    // Integration with the camera estimate
    bool exclude_moving = true;
    double memory_margin = 3.0;    // analysis px
    double min_background_share = 0.3;
    // Static-world test (parallax.hpp): where a common epipole explains the
    // background's residuals, a keypoint is a candidate only for the part of
    // its residual across its epipolar line.
    bool parallax = true;
    EpipoleParams epipole;
    double parallax_sign_share = 0.9;  // one sign of the background's parallax this common makes the other motion
    int parallax_min_chain = 4;  // frames a keypoint is followed before it can be moving, with depth
    // The frame difference (refinement, track search) in a frame that shows
    // parallax: over diff_max_lag frames the structure around an object moves
    // by several pixels and swamps its difference, so it looks back at most
    // parallax_diff_lag frames and first registers the surface around the
    // object (a road, a roof) by a shift of up to parallax_align px.
    int parallax_diff_lag = 15;
    int parallax_align = 3;
    // Motion that only the frame difference sees, in a frame that shows
    // parallax: raised structure moves against the ground around it, so its
    // difference looks like a mover's. The full-frame scan does not run there
    // (parallax_scan), and the search carries a track at most
    // parallax_search_frames frames after its last keypoint support
    // (docs/moving_objects.md, "Motion only the frame difference sees, with depth").
    bool parallax_scan = false;
    int parallax_search_frames = 10;
    // The search's patch test (depth only): after this many frames without
    // keypoints a track is not carried onto a patch that moved as raised
    // structure does; the test looks at most patch_max_radius px.
    int patch_after_frames = 3;
    int patch_max_radius = 16;
    TrackerParams tracker;
};

// Throws std::invalid_argument on a bad rule or out-of-range values.
void validate(const MovingObjectParams& p);

// One detected region of a frame (before tracking).
struct ObjectDetection {
    cv::Rect2d box;          // analysis px
    cv::Point2d velocity;    // residual px/frame
    double velocity_sigma = 0.0;
    bool has_velocity = false;
    int points = 0;          // candidate keypoints in it (0: found by the frame difference alone)
    double score = 0.0;
    bool refined = false;    // box from the frame difference
    bool lone = false;       // one keypoint (kept only when the frame difference confirms it)
};

struct FrameDetections {
    std::vector<uint8_t> candidate;          // per match
    std::vector<double> thresholds;          // T_l of the windows tested (l = 1, 2, 4, ...); 0 = skipped
    std::vector<ObjectDetection> detections; // what went to the tracker
    std::vector<TrackView> tracks;           // after the update
};

class MovingObjectDetector {
public:
    MovingObjectDetector(const MovingObjectParams& p, cv::Size analysis_size);

    // Matches to leave out of frame k's camera estimate (1 = leave out): the
    // previous keypoint was moving, or sits in a remembered object region.
    std::vector<uint8_t> exclusion(const Correspondences& m) const;
    // Candidate flags of the matches under a registration of the background
    // (prev -> cur, analysis pixel coordinates), without changing any state.
    std::vector<uint8_t> candidates(const Correspondences& m, const Features& cur, const cv::Matx33d& registration,
                                    const std::vector<uint8_t>& inliers) const;
    // Frame k, in order: cur = its features, gray = its analysis-resolution
    // grey image; registration = prev -> cur of the background (a similarity
    // or, for oblique views, the ground's homography; analysis pixel
    // coordinates); motion_ok = false for the first frame or a failed
    // estimate (chains and frame history restart there).
    FrameDetections process(int64_t index, const Correspondences& m, const Features& cur, const cv::Mat& gray,
                            const cv::Matx33d& registration, bool motion_ok, const std::vector<uint8_t>& inliers);
    // After the last frame: the reportable tracks.
    std::vector<FinishedTrack> finish() { return tracker_.finish(); }
    // A similarity (centred analysis coordinates) as a pixel-coordinate matrix.
    cv::Matx33d pixel(const Similarity& s) const {
        const cv::Matx23d a = s.to_pixel_affine(size_.width, size_.height);
        return {a(0, 0), a(0, 1), a(0, 2), a(1, 0), a(1, 1), a(1, 2), 0, 0, 1};
    }

private:
    // Frame-difference detections around the predicted tracks nothing fed
    // (depth: the frame shows parallax, FrameHistory::diff_box,
    // parallax_search_frames and the patch test, patch_after_frames).
    void search_tracks(const ResidualScores& sc, std::vector<ObjectDetection>& dets) const;
    // The full-frame scan's blobs away from every region and track.
    void scan_frame(std::vector<ObjectDetection>& dets) const;
    // The chains of frame k's keypoints, for the next frame.
    std::vector<KeypointChain> next_chains(const Correspondences& m, const Features& cur, const cv::Matx33d& A,
                                           const std::vector<uint8_t>& moving) const;

    MovingObjectParams p_;
    cv::Size size_;
    std::vector<KeypointChain> chains_;    // per keypoint of the previous frame
    FrameHistory history_;                 // the frame difference's frames
    std::vector<cv::Rect2d> memory_;       // object regions of the previous frame
    std::map<int, cv::Rect2d> last_seen_;  // remembered_regions()' per-track last measured region
    MultiTracker tracker_;
};

// The object regions the next frame's camera estimate leaves out: each
// confirmed (or twice-hit) track's box and the detection that measured it,
// and for a track that only coasts, the region where it was last measured if
// that covered at least min_area (last_seen: per track key, carried by A, the
// camera motion of this frame; updated in place, forgetting tracks that have
// ended).
std::vector<cv::Rect2d> remembered_regions(const std::vector<TrackView>& tracks, const cv::Matx33d& A,
                                           std::map<int, cv::Rect2d>& last_seen, double min_area);

// The "detection after stabilization" baseline (paper §5.3.1): the same
// detector run on the stabilizer's output. Frames go in in order; stabilized
// frames are taken as registered ("identity", the paper's baseline), or are
// registered again with a RANSAC similarity ("similarity").
class StabilizedObjectDetector {
public:
    // analysis_width, detector, detector_params, ratio as for the Analyzer.
    StabilizedObjectDetector(const MovingObjectParams& p, cv::Size frame_size, int analysis_width,
                             const std::string& detector, const DetectorParams& detector_params, double ratio,
                             const std::string& registration);
    ~StabilizedObjectDetector();
    // frame: 8-bit 1/3 (BGR)/4 (RGBA) channels of frame_size. A frame that is
    // not the one after the previous restarts the chains (a cut). valid
    // (optional, CV_8U of frame_size): only keypoints on its non-zero pixels
    // count, e.g. the frame's own picture and not a border filled from other
    // frames (border=fill), so such a border never raises a detection.
    void push(const cv::Mat& frame, int64_t index, const cv::Mat& valid = cv::Mat());
    // Confirmed tracks of the last pushed frame, in frame pixels (edge convention).
    std::vector<std::pair<int, cv::Rect2d>> current() const;
    // Ends tracking; tracks in frame pixels.
    std::vector<FinishedTrack> finish();
    double scale_x() const { return fx_; }
    double scale_y() const { return fy_; }

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
    double fx_ = 1.0, fy_ = 1.0;
};

}  // namespace aerostab
