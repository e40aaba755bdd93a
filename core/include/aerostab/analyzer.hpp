// analyzer.hpp — pass 1: the global motion between each frame and the one
// before it (paper §4.1): features on a grayscale, optionally downscaled copy,
// ratio-test matching, RANSAC similarity, least squares on the inliers.
// A frame's path: frame_preparation.hpp (grey, downscaled; shared with the
// detection-after-stabilization baseline) -> features (worker threads) ->
// correspondences -> fit (RANSAC; the moving-object exclusion stage,
// motion_exclusion.hpp, with a null implementation when detection is off)
// -> plausibility and cuts -> moving-object detection -> the log's record.
#pragma once

#include <condition_variable>
#include <deque>
#include <exception>
#include <functional>
#include <future>
#include <memory>
#include <optional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <opencv2/core.hpp>

#include "aerostab/analysis_log.hpp"
#include "aerostab/feature_detector.hpp"
#include "aerostab/matcher.hpp"
#include "aerostab/motion_exclusion.hpp"
#include "aerostab/motion_model.hpp"
#include "aerostab/moving_objects.hpp"
#include "aerostab/point_tracker.hpp"
#include "aerostab/ransac.hpp"

namespace aerostab {

struct AnalysisParams {
    int analysis_width = 480;  // frames wider than this are analysed downscaled; 0 = full size
    std::string detector = "sift";
    DetectorParams detector_params;
    // How consecutive frames are put in correspondence: "lk" tracks points
    // with pyramidal Lucas-Kanade (point_tracker.hpp) and detects and matches
    // `detector` keypoints only where tracking loses the frame; "match"
    // detects and matches in every frame (the paper; preset=paper).
    std::string tracking = "lk";
    PointTrackerParams tracker;
    double ratio = 0.8;        // Lowe ratio test
    // Guided matching (matcher.hpp): search radius as a fraction of the
    // analysis width around the position the last motion predicts; 0 = every
    // keypoint against every keypoint. Falls back to the full search when the
    // guided one finds too few matches.
    double match_radius = 0.1;
    // Camera path: the paper's similarity ("similarity", or "translation").
    // "homography": the similarity for the path, and the ground's homography
    // (RANSAC) to register the background for moving-object detection (oblique
    // views); "auto": the homography in the frames where it explains clearly
    // more matches than the similarity (structured residuals), else the similarity.
    std::string model = "auto";
    RansacParams ransac;
    // Motions beyond these are implausible between consecutive frames and are flagged as failed.
    double max_scale_change = 0.2;   // |S - 1|
    double max_rotation = 0.35;      // radians (20 degrees)
    double max_shift = 0.25;         // fraction of the frame width (x) or height (y)
    // A frame with fewer keypoints than this is "blank" (uniform, black,
    // blurred): no estimate is tried on it, and it cannot be a scene cut.
    int min_features = 16;
    // A frame that does not match the one before it although both have
    // texture is a scene cut when the correlation of their 16x12 thumbnails
    // is below this (the same scene shifted a little stays above 0.8; two
    // unrelated scenes are near 0). 0 = never a cut: failed and interpolated.
    double cut_similarity = 0.5;
    // A frame after blank frames is matched against the last frame with
    // texture if that is at most this many frames back (flag "bridge").
    int max_bridge = 15;
    // The grey copies and feature detection run on this many worker threads,
    // frames in flight at once (0 = one per core), beside the one estimator
    // thread. The result does not depend on it.
    int threads = 0;
    // Moving-object detection integrated with the motion estimate (paper
    // §4.2, moving_objects.hpp): moving keypoints and remembered object
    // regions are kept out of the camera motion, and the tracks go to the log.
    // On by default, as in the plugin (detect=integrated).
    bool detect_objects = true;
    MovingObjectParams objects;
};

// CPU time spent in each stage so far, milliseconds (all threads).
struct StageTimes {
    int64_t frames = 0;
    double prepare = 0;    // the copy in push, then grey and downscale (worker threads)
    double features = 0;   // detection (or the tracker's pyramid and corners), worker threads
    double matching = 0;   // correspondences: descriptor matching or LK tracking
    double ransac = 0;     // RANSAC, least squares, the ground's homography
    double detection = 0;  // moving objects
    int64_t fallbacks = 0; // tracking = "lk": frames matched by descriptors because tracking lost them
    int64_t ahead = 0;     // tracking = "lk": frames tracked beside the detection of the frame before
};

// Everything the estimate of one frame produced, beyond what the log keeps.
struct FrameAnalysis {
    FrameRecord record;
    Correspondences matches;        // analysis-resolution pixel coordinates
    std::vector<uint8_t> inliers;
    std::vector<double> residuals;  // analysis-resolution pixels
    // With detect_objects: per match, 1 when it was a moving candidate (and so
    // left out of the final motion fit); the regions handed to the tracker
    // (input-frame pixels) and the tracker's state after this frame.
    std::vector<uint8_t> moving;
    std::vector<double> thresholds;  // T_l of the residual windows l = 1, 2, 4, ... (analysis px; 0 = not tested)
    std::vector<cv::Rect2d> detections;
    std::vector<TrackView> tracks;  // analysis pixels
};

// Frames go in with push(), in order; analyses come out of next(), in the
// same order. Three kinds of thread share the work, so that the caller (a
// host decoding the next frame) waits on none of it:
// - workers make each frame's grey copy, pyramid and corners (or keypoints),
//   several frames in flight;
// - one estimator thread runs the per-frame chain (correspondences, fit,
//   moving objects) in frame order, because each step needs the frame
//   before it;
// - while it detects the moving objects of frame k, the tracking of frame
//   k + 1 runs beside it (it needs frame k's points and motion, not its
//   objects). The results are those of one thread doing it all in order.
class Analyzer {
public:
    // Throws std::invalid_argument on an unknown detector/model or bad sizes.
    Analyzer(const AnalysisParams& params, cv::Size frame_size);
    ~Analyzer();
    Analyzer(const Analyzer&) = delete;
    Analyzer& operator=(const Analyzer&) = delete;

    // frame: 8-bit, 1, 3 (BGR) or 4 (RGBA/BGRA) channels, of frame_size; the
    // pixels are copied before push returns, and made grey and downscaled on
    // a worker thread. Blocks while too many frames are in flight.
    void push(const cv::Mat& frame);
    // A luma plane (planar.hpp's luma_to_grey: CV_8U, or CV_16U of `bits`
    // bits), copied likewise; its levels are stretched on the worker too.
    void push_luma(const cv::Mat& y, bool full_range, int bits);
    // The next analysis in frame order. With wait, blocks until it is ready;
    // returns false when nothing is pending (or, without wait, not ready yet).
    bool next(FrameAnalysis& out, bool wait);
    // push + next(wait): one frame in, its analysis out (tests, simple callers).
    const FrameAnalysis& analyze(const cv::Mat& frame);

    // With detect_objects, after the last analysis came out of next(): the
    // reportable tracks, as object records of frames 0 .. frame_count-1
    // (input-frame pixels). Ends the tracking; call once.
    std::vector<std::vector<ObjectRecord>> finish_objects(int64_t frame_count);

    cv::Size frame_size() const { return frame_size_; }
    StageTimes stage_times() const;
    cv::Size analysis_size() const { return analysis_size_; }

private:
    struct Slot {
        int64_t index = 0;
        // The pixels as pushed, until the worker makes `gray` and `thumb` of
        // them (luma: a Y plane of luma_bits, with its range).
        cv::Mat raw;
        bool luma = false, full_range = false;
        int luma_bits = 8;
        cv::Mat gray;  // analysis resolution (kept for the frame difference with detect_objects)
        cv::Mat thumb; // 16x12 mean luma: tells a scene cut from a failed match
        Features features;
        TrackFrame track;  // tracking = "lk"
        bool claimed = false, done = false;
        std::exception_ptr error;
    };
    enum class Registration { Similarity, Homography, Auto };
    struct PlaneFit {
        bool use = false;
        cv::Matx33d H = cv::Matx33d::eye();  // centred analysis coordinates
        std::vector<uint8_t> inliers;
        int count = 0;
    };
    // The ground's homography over the allowed matches (less `leave_out`).
    PlaneFit plane_fit(const std::vector<cv::Point2d>& src, const std::vector<cv::Point2d>& dst,
                       const std::vector<uint8_t>& allowed, double threshold, int similarity_inliers,
                       const std::vector<uint8_t>* leave_out) const;
    void worker(FeatureDetector& detector);  // owns its detector: detectors are not thread-safe
    // push's copy of the pixels (luma: a Y plane), the wait for room, the slot.
    void enqueue(const cv::Mat& pixels, bool luma, bool full_range, int bits);
    void estimator();                          // the estimator thread: estimate() of each slot, in order
    // Frame k + 1's tracking, done while frame k's objects are detected.
    struct TrackAhead {
        int64_t index = -1;       // of the frame tracked into
        Similarity motion;        // the prediction it started from
        Correspondences matches;
        std::vector<cv::KeyPoint> tracked;
        double ms = 0.0;
    };
    // Starts the tracking of frame index + 1 from frame index (its points in
    // `cur`, its pyramid in `track`, its motion `motion`) when that frame is
    // ready and will be tracked into (not blank, not bridged).
    std::future<TrackAhead> track_ahead(int64_t index, bool blank, const Features& cur, const TrackFrame& track,
                                        const Similarity& motion);
    // Waits for `ahead` (if started) and keeps its result in `into`.
    static void take_ahead(std::future<TrackAhead>& ahead, std::optional<TrackAhead>& into);
    // One frame's estimate, in the estimator thread, in frame order:
    // correspond -> fit_motion (RANSAC, the exclusion stage, the ground's
    // homography) -> plausibility and cuts -> detect -> the record.
    FrameAnalysis estimate(int64_t index, Features cur, TrackFrame track, const cv::Mat& gray, const cv::Mat& thumb);
    struct MotionFit {
        bool ok = false;        // RANSAC found a model
        Similarity model;       // centred analysis px
        int inliers = 0;
        PlaneFit plane;
        std::vector<cv::Point2d> src, dst;  // the matches, centred
        std::vector<uint8_t> usable;        // what the exclusion stage let into the fit
        double t2 = 0.0;                    // squared inlier threshold
        // The background's registration for the detector (prev -> cur,
        // analysis pixels): the similarity, or the ground's homography.
        cv::Matx33d registration(cv::Point2d centre) const;
    };
    cv::Point2d centre() const;  // of the analysis frame
    // The correspondences with `base` (descriptor matching) or the frame
    // before (tracking = "lk"); fills cur's points.
    Correspondences correspond(int64_t index, const Features& base, bool bridged, bool blank, Features& cur,
                               const TrackFrame& track, const cv::Mat& gray);
    // Fills r's inliers and residuals.
    MotionFit fit_motion(FrameAnalysis& r, const Features& cur, const MotionExclusion& exclusion);
    void refit_without_moving(FrameAnalysis& r, const Features& cur, const MotionExclusion& exclusion, MotionFit& f);
    // Moving-object detection of the frame (restart: no usable motion from the frame before).
    void detect(FrameAnalysis& r, int64_t index, const Features& cur, const cv::Mat& gray, bool restart,
                const MotionFit* fit, bool good);
    bool plausible(const Similarity& m) const;
    void record_motion(const Similarity& m, int inlier_count, FrameRecord& rec) const;
    // tracking = "lk": the correspondences with the frame before (or, after
    // blank frames, the last with texture); fills cur's points.
    Correspondences track_into(int64_t index, const TrackFrame& track, const cv::Mat& gray, bool bridged,
                               Features& cur);
    // Where tracking into the next frame starts: the last good motion, or none.
    Similarity prediction() const { return have_last_motion_ ? last_motion_ : Similarity{}; }
    // Tracks the frame before's points into `track`, starting from `start`.
    Correspondences track_from(const TrackFrame& track, const Similarity& start,
                               std::vector<cv::KeyPoint>& tracked) const;
    // After a frame's estimate: it becomes the previous frame (and, with
    // texture, the reference for frames after blank ones).
    void remember(int64_t index, bool blank, Features cur, TrackFrame track, const cv::Mat& gray, const cv::Mat& thumb);
    // Detects and matches keypoints of base_gray and gray (tracking lost);
    // cur gets the keypoints, then track's corners for the next frame to track.
    Correspondences match_fallback(const cv::Mat& base_gray, const cv::Mat& gray, const TrackFrame& track,
                                   Features& cur);

    AnalysisParams params_;
    cv::Size frame_size_, analysis_size_;
    std::vector<std::unique_ptr<FeatureDetector>> detectors_;  // one per worker: not shared across threads
    std::unique_ptr<MotionModel> model_;
    Registration registration_ = Registration::Similarity;
    Features prev_;
    cv::Mat prev_thumb_;
    Similarity last_motion_;  // the last good motion (centred analysis px): guided matching's prediction
    bool have_last_motion_ = false;
    int last_matches_ = 0;
    Features ref_;            // the last frame with texture (bridges blank frames)
    cv::Mat ref_thumb_;
    std::optional<int64_t> ref_index_;  // none until a frame with texture
    std::unique_ptr<MovingObjectDetector> objects_;
    // What keeps moving objects out of the fit: the detector's (integrated
    // detection with exclude_moving), else nothing (also for bridged frames).
    std::unique_ptr<MotionExclusion> exclusion_;
    NullMotionExclusion no_exclusion_;
    // tracking = "lk": the frame before's pyramid and grey, the last textured
    // frame's grey (bridges), and a detector for the fallback in this thread.
    bool lk_ = false;
    TrackFrame prev_track_;
    cv::Mat prev_gray_, ref_gray_;
    std::unique_ptr<FeatureDetector> fallback_detector_;
    bool prev_blank_ = true;
    std::optional<TrackAhead> ahead_;  // the estimator's: frame k + 1's tracking, done beside frame k
    StageTimes est_times_;  // the estimator's own stages, copied into times_ after each frame
    StageTimes times_;      // under mutex_
    int64_t next_index_ = 0;
    size_t max_in_flight_ = 1, max_slots_ = 1;

    mutable std::mutex mutex_;
    std::condition_variable work_cv_, done_cv_, result_cv_;
    std::deque<Slot> slots_;
    struct Result {
        FrameAnalysis analysis;
        std::exception_ptr error;
    };
    std::deque<Result> results_;  // estimated, waiting for next()
    bool estimating_ = false;     // the estimator holds a slot
    bool stop_ = false;
    std::vector<std::thread> workers_;
    std::thread estimator_;
    FrameAnalysis result_;
};

}  // namespace aerostab
