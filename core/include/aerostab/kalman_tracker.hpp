// kalman_tracker.hpp — multi-object tracking of the moving regions (paper
// §4.2, eq. 15-16): one constant-velocity Kalman filter per track,
// prediction -> gated association (Hungarian, assignment.hpp) -> correction.
// The association cost of a track and a detection is the Mahalanobis
// distance of the box centre (gated at gate_chi2, unless closer than
// gate_min_px or overlapping at IoU >= 0.1) over the gate, plus 1 - IoU, plus
// the Mahalanobis distance of the velocities over the gate when the detection
// measured one (objects crossing each other move differently; a track with
// velocity_gate_hits hits never pairs with a velocity outside the gate); pairs
// whose box areas differ more than max_area_ratio never pair.
//
// Coordinates are analysis pixels of the current frame ("edge" convention:
// pixel i spans [i, i+1)). The camera moves, so at the start of every frame
// each track is first carried into the new frame by the estimated camera
// motion; its velocity is therefore the object's motion over the ground.
//
// State x = [cx, cy, vx, vy, w, h]: the box centre moves with constant
// velocity (white-noise acceleration of std `accel` px/frame^2, eq. 15), the
// box size follows a random walk; the measurement is [cx, cy, w, h] (eq. 16),
// plus the region's residual velocity [vx, vy] when the detector has one.
//
// Life of a track (all numbers are TrackerParams):
//   * a detection that no track takes starts a *tentative* track;
//   * it is *confirmed* after `confirm_hits` hits; a tentative track that
//     misses more than `tentative_max_misses` frames in a row is dropped and
//     never reported;
//   * a confirmed track with no detection *coasts* on its prediction; after
//     more than `max_misses` consecutive misses it *ends* (its last misses are
//     not reported: a track ends at its last measured frame);
//   * a detection that covers the predictions of two or more confirmed
//     tracks moving differently (objects passing each other, seen as one
//     region) corrects none of them: they coast on their velocities, and those
//     frames are not misses (for up to 2 * max_misses frames). Exceptions and
//     follow-ups of such a crossing:
//       - one track dominates the detection (its box >= 3x each other's, the
//         detection <= 2x its box, each other track settled and moving
//         clearly otherwise, see below: a vehicle with a person beside it):
//         that one is corrected, the others coast;
//       - in the frame after, a track whose detection still touches (> 10 %)
//         another track of the crossing moving clearly otherwise (velocities
//         apart by >= max(0.5 px/frame, half the faster)) keeps coasting: the
//         blob splits gradually, and its parts would bend the velocities;
//       - two such tracks of a crossing (inside a merged detection this frame
//         or the one before) are never each other's duplicate;
//   * ids are handed out at confirmation, 1, 2, 3, ... and never reused;
//   * finish() stitches a track that ended to one that started soon after
//     where it was heading (see stitch_gap): the gap is filled with boxes
//     interpolated over the ground, and the later track keeps the earlier id
//     (its own id is then never used);
//   * finish() then extends every reported track back in time for up to
//     `backfill` frames (see there);
//   * a track that does not get `min_travel` analysis pixels over the ground
//     from where it started is stationary — a parked car, a flickering edge —
//     and is never reported. Start and end are the mean ground positions of
//     its first and last measured frames (up to 5 each, a third of them at
//     most), so jitter of the boxes does not count as travel.
//
// Where: the filter in kalman_tracker.cpp, the cost in association.cpp,
// crossings in crossings.cpp, births, duplicates and retirement in
// track_lifecycle.cpp; finish() in offline_stitching.hpp and backfill.hpp.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "aerostab/box_geometry.hpp"
#include "aerostab/ground_map.hpp"
#include "aerostab/track_record.hpp"

namespace aerostab {

struct TrackerParams {
    int confirm_hits = 3;
    // A track started by a detection without keypoints (the frame-difference
    // scan) needs this many hits to be confirmed, unless keypoints join it.
    int confirm_hits_scan = 8;
    int tentative_max_misses = 2;
    int max_misses = 15;
    double gate_chi2 = 13.8;     // Mahalanobis gate on the centre innovation (chi-square, 2 dof, 99.9 %)
    double gate_min_px = 4.0;    // a detection this close to the prediction is never gated out
    // A track with this many hits never takes a detection whose measured
    // velocity is outside the gate (gate_chi2) of its own: objects passing.
    int velocity_gate_hits = 5;
    double accel = 0.1;          // px/frame^2, process noise of the velocity
    double meas_sigma = 1.0;     // px, centre measurement noise (grows with box size, see .cpp)
    double size_sigma = 0.5;     // px/frame, random walk of the box size
    double velocity_sigma = 0.3; // px/frame, noise of a detector's velocity measurement
    double min_travel = 3.0;     // analysis px over the ground before a track is reported
    double max_area_ratio = 4.0; // a detection and a track whose box areas differ more never pair
                                 // (x4 more for a detection that contains the track: fragments joining)
    // Two measured tracks that overlap by half of the smaller box, or come
    // within duplicate_gap px of each other while moving alike (velocities
    // within max(0.3, 30 %)), are one object: the one with fewer hits ends.
    double duplicate_gap = 2.0;
    // Fragments of one large object: two tracks moving alike within
    // fragment_gap_ratio x the larger box's longer side of each other are one
    // object too; a fragment that lived inside its absorber is never reported.
    double fragment_gap_ratio = 0.5;
    // Offline stitching in finish(): a track that starts at most stitch_gap
    // frames after another ended, where the other's constant-velocity
    // extrapolation over the ground puts it (within stitch_radius + 0.2 px per
    // frame of gap), with a similar box, continues it under its id.
    int stitch_gap = 60;
    double stitch_radius = 6.0;
    // Offline backfill in finish(): a reported track is extended back in time
    // over the ground, at the velocity of its first measured frames, for up
    // to backfill frames (detection lags an object's appearance: the clip's
    // first frames, or entering the view), while its box stays inside the
    // frame and off every other reported track.
    int backfill = 30;
    // Offline: a track measured in fewer frames than this is not reported
    // (evidence consistent over time; 0 = off). 20: see README "Defaults".
    int min_report_frames = 20;
};

// Measurement noise (std, px) of the centre of a w x h box: localisation
// gets worse with size.
double centre_sigma(const TrackerParams& p, double w, double h);

struct TrackDetection {
    cv::Rect2d box;             // analysis px, current frame
    double confidence = 0.5;    // 0..1
    bool has_velocity = false;  // residual velocity from keypoints
    cv::Point2d velocity;       // px/frame
    double velocity_sigma = 0.0;  // its uncertainty (0: TrackerParams::velocity_sigma)
    bool keypoints = true;      // from moving keypoints (false: frame difference alone)
};

// A track as it stands in the current frame.
struct TrackView {
    int key = 0;        // internal, unique per tracker (tentative tracks have one too)
    int id = 0;         // public id once confirmed, else 0
    cv::Rect2d box;
    cv::Point2d velocity;
    int hits = 0;
    int misses = 0;     // consecutive
    bool confirmed = false;
    bool measured = false;  // had a detection this frame
    cv::Rect2d measurement;  // that detection's box (empty when not measured)
    int since_keypoints = 0;  // frames since the last detection from keypoints
    double travel = 0.0;    // ground distance between the start and the end so far (see travel())
};

class MultiTracker {
public:
    explicit MultiTracker(const TrackerParams& p);

    // Start of `frame`: carry every track by the camera motion (analysis
    // pixels, a similarity or a homography, previous frame -> this one), then
    // predict one frame. Without a known motion (first frame, failed
    // estimate) the tracks stay put.
    void predict(int64_t frame, const cv::Matx33d& prev_to_cur, bool motion_known);
    void predict(int64_t frame, const cv::Matx23d& a, bool motion_known) {
        predict(frame, cv::Matx33d(a(0, 0), a(0, 1), a(0, 2), a(1, 0), a(1, 1), a(1, 2), 0, 0, 1), motion_known);
    }
    // Associate, correct, start and end tracks for the frame given to predict().
    void update(const std::vector<TrackDetection>& detections);
    // Tracks in the current frame (predicted before update(), corrected after).
    std::vector<TrackView> tracks() const;
    // Ends every live track; returns all reportable tracks in id order
    // (offline_stitching.hpp, then backfill.hpp).
    std::vector<FinishedTrack> finish();
    const TrackerParams& params() const { return p_; }
    // The frame (analysis px) the boxes live in; backfill needs it (no backfill without).
    void set_frame_size(cv::Size s) { frame_size_ = s; }

private:
    using Vec6 = Eigen::Matrix<double, 6, 1>;
    using Mat6 = Eigen::Matrix<double, 6, 6>;
    struct Track {
        int key = 0, id = 0;
        Vec6 x;
        Mat6 P;
        int hits = 0, misses = 0;
        bool confirmed = false, measured = false;
        cv::Rect2d measurement;  // the box of this frame's detection
        int since_keypoints = 0;
        int occluded = 0;  // consecutive frames inside a merged detection
        std::optional<int64_t> last_occluded;  // the last frame it was
        bool scan_born = false;  // started by a detection without keypoints, none joined yet
        // Set when another track (this key) took it over as its duplicate or
        // fragment: it ends in this frame's update.
        std::optional<int> absorbed_by;
        std::vector<TrackPoint> points;
        std::vector<cv::Point2d> point_ground;  // box centre over the ground, per point
        std::vector<cv::Point2d> ground;        // the same, measured points only
    };
    // Detections that hold two or more confirmed tracks moving differently
    // (crossings.cpp).
    struct Crossings {
        std::vector<char> merged;                // per detection
        std::vector<std::vector<int>> covered_by;  // per track: the detections covering it
        std::vector<int> dominant;               // per detection: the track it still measures (-1: none)
    };

    // The Kalman filter (kalman_tracker.cpp).
    cv::Rect2d box_of(const Track& t) const;
    void correct(Track& t, const TrackDetection& d);
    // Association (association.cpp): per track the detection it takes (-1: none).
    std::vector<int> associate(const std::vector<TrackDetection>& dets) const;
    double association_cost(const Track& t, const TrackDetection& d) const;
    // Crossings (crossings.cpp).
    Crossings find_crossings(const std::vector<TrackDetection>& dets) const;
    // Whether track i coasts through this frame instead of taking its match.
    bool coasts(int i, const std::vector<TrackDetection>& dets, const std::vector<int>& match, const Crossings& c);
    bool recently_occluded(const Track& t) const;
    // Life of a track (track_lifecycle.cpp).
    void measure(Track& t, const TrackDetection* d);
    void start_tracks(const std::vector<TrackDetection>& dets, const std::vector<char>& taken);
    void absorb_duplicates();
    void record_and_retire();
    void retire(Track& t);

    TrackerParams p_;
    std::vector<Track> live_;
    std::vector<EndedTrack> done_;
    int64_t frame_ = -1;
    GroundMap ground_;
    int next_key_ = 1, next_id_ = 1;
    cv::Size frame_size_;
};

// Velocities within max(0.3 px/frame, 30 %): one object, or objects moving together.
bool moving_alike(const Eigen::Vector2d& va, const Eigen::Vector2d& vb);
// Clearly different velocities (apart by >= max(0.5 px/frame, half the
// faster one)): two objects crossing, not fragments of one with noisy velocities.
bool moving_apart(const Eigen::Vector2d& va, const Eigen::Vector2d& vb);

}  // namespace aerostab
