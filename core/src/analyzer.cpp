#include "aerostab/analyzer.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <stdexcept>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "aerostab/box_geometry.hpp"
#include "aerostab/frame_preparation.hpp"
#include "aerostab/matcher.hpp"
#include "aerostab/planar.hpp"

namespace aerostab {

namespace {

// Adds the time from construction to destruction to `acc` (milliseconds).
class StageClock {
public:
    explicit StageClock(double& acc) : acc_(acc), start_(std::chrono::steady_clock::now()) {}
    ~StageClock() { acc_ += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start_).count(); }
    StageClock(const StageClock&) = delete;
    StageClock& operator=(const StageClock&) = delete;

private:
    double& acc_;
    std::chrono::steady_clock::time_point start_;
};

double ms_since(std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
}

// Where `motion` (centred about ca) expects a point of the frame before: the LK start.
std::function<cv::Point2f(const cv::Point2f&)> predictor(const Similarity& motion, cv::Point2d ca) {
    return [motion, ca](const cv::Point2f& q) {
        const cv::Point2d p = motion.apply(cv::Point2d(q.x, q.y) - ca) + ca;
        return cv::Point2f(static_cast<float>(p.x), static_cast<float>(p.y));
    };
}

bool same(const Similarity& x, const Similarity& y) {
    return x.a == y.a && x.b == y.b && x.tx == y.tx && x.ty == y.ty;
}

}  // namespace

Analyzer::Analyzer(const AnalysisParams& params, cv::Size frame_size)
    : params_(params), frame_size_(frame_size) {
    if (frame_size.width < 1 || frame_size.height < 1) throw std::invalid_argument("frame size must be positive");
    // "homography" and "auto" fit the paper's similarity for the camera path
    // and register the background with a homography where it helps.
    const bool plane = params.model == "homography" || params.model == "auto";
    model_ = make_motion_model(plane ? "similarity" : params.model);
    if (!model_) throw std::invalid_argument("unknown motion model '" + params.model + "' (similarity|translation|homography|auto)");
    registration_ = params.model == "homography" ? Registration::Homography
                    : params.model == "auto"     ? Registration::Auto
                                                 : Registration::Similarity;
    if (params.tracking != "lk" && params.tracking != "match")
        throw std::invalid_argument("unknown tracking '" + params.tracking + "' (lk|match)");
    lk_ = params.tracking == "lk";
    if (lk_) {
        fallback_detector_ = make_feature_detector(params.detector, params.detector_params);
        if (!fallback_detector_) throw std::invalid_argument("unknown feature detector '" + params.detector + "'");
    }
    analysis_size_ = analysis_size_for(frame_size, params.analysis_width);
    const int n = params.threads > 0 ? params.threads : std::max(1u, std::thread::hardware_concurrency());
    for (int i = 0; i < n; ++i) {
        detectors_.push_back(make_feature_detector(params.detector, params.detector_params));
        if (!detectors_.back()) throw std::invalid_argument("unknown feature detector '" + params.detector + "'");
    }
    max_in_flight_ = 2 * static_cast<size_t>(n);
    max_slots_ = 2 * max_in_flight_;  // prepared frames waiting for the estimator count here
    if (params.detect_objects) objects_ = std::make_unique<MovingObjectDetector>(params.objects, analysis_size_);
    if (objects_ && params.objects.exclude_moving)
        exclusion_ = std::make_unique<DetectorMotionExclusion>(*objects_, params.objects.min_background_share);
    for (int i = 0; i < n; ++i) workers_.emplace_back([this, i] { worker(*detectors_[i]); });
    estimator_ = std::thread([this] { estimator(); });
}

Analyzer::~Analyzer() {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        stop_ = true;
    }
    work_cv_.notify_all();
    done_cv_.notify_all();
    for (auto& t : workers_) t.join();
    estimator_.join();
}

void Analyzer::worker(FeatureDetector& detector) {
    std::unique_lock<std::mutex> lock(mutex_);
    for (;;) {
        Slot* job = nullptr;
        work_cv_.wait(lock, [&] {
            if (stop_) return true;
            for (auto& s : slots_)
                if (!s.claimed) { job = &s; return true; }
            return false;
        });
        if (stop_) return;
        job->claimed = true;
        const cv::Mat raw = job->raw;
        const bool luma = job->luma, full_range = job->full_range;
        const int bits = job->luma_bits;
        lock.unlock();
        const auto start = std::chrono::steady_clock::now();
        cv::Mat gray, thumb;
        Features f;
        TrackFrame track;
        std::exception_ptr err;
        double prepare_ms = 0.0;
        try {
            gray = analysis_gray(luma ? luma_to_grey(raw, full_range, bits) : raw, analysis_size_);
            cv::resize(gray, thumb, cv::Size(16, 12), 0, 0, cv::INTER_AREA);
            prepare_ms = ms_since(start);
            if (lk_) track = prepare_track_frame(gray, params_.tracker);
            else f = detector.detect(gray);
        } catch (...) {
            err = std::current_exception();
        }
        const double ms = ms_since(start);
        lock.lock();
        times_.prepare += prepare_ms;
        times_.features += ms - prepare_ms;
        // std::deque keeps element addresses stable under push_back/pop_front of other elements.
        job->raw.release();
        job->gray = gray;
        job->thumb = thumb;
        job->features = std::move(f);
        job->track = std::move(track);
        job->error = err;
        job->done = true;
        if (!objects_ && !lk_) job->gray.release();
        done_cv_.notify_all();
    }
}

void Analyzer::push(const cv::Mat& frame) {
    if (frame.size() != frame_size_ || frame.depth() != CV_8U)
        throw std::invalid_argument("frame does not match the analysis geometry");
    if (frame.channels() != 1 && frame.channels() != 3 && frame.channels() != 4)
        throw std::invalid_argument("unsupported channel count");
    enqueue(frame, false, false, 8);
}

void Analyzer::push_luma(const cv::Mat& y, bool full_range, int bits) {
    if (y.size() != frame_size_ || y.channels() != 1 || y.depth() != (bits > 8 ? CV_16U : CV_8U) || bits < 8 ||
        bits > 16)
        throw std::invalid_argument("luma plane does not match the analysis geometry");
    enqueue(y, true, full_range, bits);
}

// Only the copy is made here: the grey image, the downscale and the
// thumbnail are the workers' (they were 3-5 ms a 1080p frame in the
// caller's thread, which pass 1's speed hangs on).
void Analyzer::enqueue(const cv::Mat& pixels, bool luma, bool full_range, int bits) {
    Slot s;
    const auto start = std::chrono::steady_clock::now();
    s.raw = pixels.clone();  // the caller's buffer is not ours to keep
    const double ms = ms_since(start);
    s.luma = luma;
    s.full_range = full_range;
    s.luma_bits = bits;
    std::unique_lock<std::mutex> lock(mutex_);
    times_.prepare += ms;
    // Wait for the workers to keep up, and the estimator.
    done_cv_.wait(lock, [&] {
        size_t busy = 0;
        for (const auto& sl : slots_) busy += !sl.done;
        return busy < max_in_flight_ && slots_.size() < max_slots_;
    });
    s.index = next_index_++;
    slots_.push_back(std::move(s));
    work_cv_.notify_one();
}

void Analyzer::estimator() {
    std::unique_lock<std::mutex> lock(mutex_);
    for (;;) {
        done_cv_.wait(lock, [&] { return stop_ || (!slots_.empty() && slots_.front().done); });
        if (stop_) return;
        Slot s = std::move(slots_.front());
        slots_.pop_front();
        estimating_ = true;
        lock.unlock();
        done_cv_.notify_all();  // room for another push
        Result r;
        r.error = s.error;
        if (!r.error) {
            try {
                r.analysis = estimate(s.index, std::move(s.features), std::move(s.track), s.gray, s.thumb);
            } catch (...) {
                r.error = std::current_exception();
            }
        }
        lock.lock();
        // The workers' stages are counted in times_ itself; every other is the estimator's.
        const double prepare = times_.prepare, features = times_.features;
        times_ = est_times_;
        times_.prepare = prepare;
        times_.features = features;
        results_.push_back(std::move(r));
        estimating_ = false;
        result_cv_.notify_all();
    }
}

bool Analyzer::next(FrameAnalysis& out, bool wait) {
    Result r;
    {
        std::unique_lock<std::mutex> lock(mutex_);
        const auto pending = [&] { return !slots_.empty() || estimating_; };
        if (results_.empty()) {
            if (!wait || !pending()) return false;
            result_cv_.wait(lock, [&] { return !results_.empty() || !pending(); });
            if (results_.empty()) return false;
        }
        r = std::move(results_.front());
        results_.pop_front();
    }
    if (r.error) std::rethrow_exception(r.error);
    out = std::move(r.analysis);
    return true;
}

StageTimes Analyzer::stage_times() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return times_;
}

const FrameAnalysis& Analyzer::analyze(const cv::Mat& frame) {
    push(frame);
    next(result_, true);
    return result_;
}

namespace {

// Zero-mean normalized correlation of two thumbnails (1 = same picture up to
// brightness and contrast); 1 when either is flat, which says nothing.
double thumb_correlation(const cv::Mat& a, const cv::Mat& b) {
    cv::Mat fa, fb;
    a.convertTo(fa, CV_64F);
    b.convertTo(fb, CV_64F);
    cv::Scalar ma, sa, mb, sb;
    cv::meanStdDev(fa, ma, sa);
    cv::meanStdDev(fb, mb, sb);
    if (sa[0] < 1.0 || sb[0] < 1.0) return 1.0;
    return (fa - ma[0]).dot(fb - mb[0]) / (double(fa.total()) * sa[0] * sb[0]);
}

}  // namespace

Analyzer::PlaneFit Analyzer::plane_fit(const std::vector<cv::Point2d>& src, const std::vector<cv::Point2d>& dst,
                                       const std::vector<uint8_t>& allowed, double threshold, int similarity_inliers,
                                       const std::vector<uint8_t>* leave_out) const {
    PlaneFit out;
    std::vector<cv::Point2f> s, d;
    for (size_t i = 0; i < src.size(); ++i)
        if (allowed[i] && !(leave_out && (*leave_out)[i])) {
            s.emplace_back(static_cast<float>(src[i].x), static_cast<float>(src[i].y));
            d.emplace_back(static_cast<float>(dst[i].x), static_cast<float>(dst[i].y));
        }
    if (s.size() < 12) return out;
    // RANSAC with the similarity's chi-square threshold (OpenCV seeds its
    // sampler the same way on every call: the same matches give the same fit).
    cv::Mat mask;
    const cv::Mat H = cv::findHomography(s, d, cv::RANSAC, threshold, mask, 500, 0.995);
    if (H.empty()) return out;
    cv::Matx33d h;
    H.convertTo(cv::Mat(3, 3, CV_64F, h.val), CV_64F);
    if (!(std::fabs(h(2, 2)) > 1e-12)) return out;
    h *= 1.0 / h(2, 2);
    // A homography that bends far from the similarity inside the frame is a
    // degenerate fit, not a view.
    if (std::fabs(h(2, 0)) * analysis_size_.width > 0.3 || std::fabs(h(2, 1)) * analysis_size_.height > 0.3) return out;
    out.H = h;
    out.inliers.assign(src.size(), 0);
    int n = 0;
    const double t2 = threshold * threshold;
    for (size_t i = 0; i < src.size(); ++i) {
        if (!allowed[i]) continue;
        const double w = h(2, 0) * src[i].x + h(2, 1) * src[i].y + h(2, 2);
        const double ex = (h(0, 0) * src[i].x + h(0, 1) * src[i].y + h(0, 2)) / w - dst[i].x;
        const double ey = (h(1, 0) * src[i].x + h(1, 1) * src[i].y + h(1, 2)) / w - dst[i].y;
        out.inliers[i] = ex * ex + ey * ey < t2;
        n += out.inliers[i];
    }
    out.count = n;
    // "auto": the homography only where the similarity leaves structured
    // residuals, i.e. where it explains clearly more of the matches (an
    // oblique view's perspective). Measured alternative, not kept: also where
    // the similarity's median residual on the common inliers is 1.3x the
    // homography's (real oblique flight: 0.6 -> 8 boxes per frame).
    out.use = registration_ == Registration::Homography ||
              n >= similarity_inliers + std::max(8.0, 0.08 * similarity_inliers);
    return out;
}

Correspondences Analyzer::match_fallback(const cv::Mat& base_gray, const cv::Mat& gray, const TrackFrame& track,
                                         Features& cur) {
    const Features base = fallback_detector_->detect(base_gray);
    cur = fallback_detector_->detect(gray);
    Correspondences m = match_ratio(base, cur, params_.ratio);
    // The next frame tracks this one's own corners, added after the matched
    // keypoints (which keep their indices). Tracking only carries points
    // with class_id >= 0: with the descriptor keypoints alone it found
    // nothing to follow, and every later frame fell back too (SIFT in each
    // frame: 130 ms instead of 8 at 1080p, from the first cut or jerk on).
    for (auto& k : cur.keypoints) k.class_id = -1;
    const auto seeds = seed_points(track, params_.tracker);
    cur.keypoints.insert(cur.keypoints.end(), seeds.begin(), seeds.end());
    cur.descriptors.release();  // no longer one per keypoint; tracking needs none
    return m;
}

Correspondences Analyzer::track_into(int64_t index, const TrackFrame& track, const cv::Mat& gray, bool bridged,
                                     Features& cur) {
    if (bridged) return match_fallback(ref_gray_, gray, track, cur);
    const Similarity motion = prediction();
    Correspondences m;
    if (ahead_ && ahead_->index == index && same(ahead_->motion, motion)) {  // tracked beside the last detection
        m = std::move(ahead_->matches);
        cur.keypoints = std::move(ahead_->tracked);
        est_times_.matching += ahead_->ms;
        ++est_times_.ahead;
    } else {
        m = track_from(track, motion, cur.keypoints);
    }
    ahead_.reset();
    // Few survivors: a jump LK could not follow, or another scene. Descriptors
    // find the first; the second fails there too and becomes a cut.
    const size_t enough = std::max<size_t>(4 * static_cast<size_t>(params_.ransac.min_inliers), prev_.keypoints.size() / 5);
    if (m.prev.size() < enough && !same(motion, Similarity{})) {
        // The start was the last motion: after a jerk that is far off, while
        // the camera is back to its slow motion. Tracking from no motion costs
        // a tenth of the descriptors.
        std::vector<cv::KeyPoint> kept;
        Correspondences still = track_from(track, Similarity{}, kept);
        if (still.prev.size() >= enough) {
            cur.keypoints = std::move(kept);
            return still;
        }
    }
    if (m.prev.size() < enough) {
        ++est_times_.fallbacks;
        return match_fallback(prev_gray_, gray, track, cur);
    }
    return m;
}

Correspondences Analyzer::track_from(const TrackFrame& track, const Similarity& start,
                                     std::vector<cv::KeyPoint>& tracked) const {
    return track_points(prev_track_, prev_.keypoints, track, params_.tracker, predictor(start, centre()), tracked);
}

std::future<Analyzer::TrackAhead> Analyzer::track_ahead(int64_t index, bool blank, const Features& cur,
                                                        const TrackFrame& track, const Similarity& motion) {
    if (!lk_ || blank) return {};  // after a blank frame the next one may be bridged
    TrackFrame next;
    {
        std::lock_guard<std::mutex> lock(mutex_);
        if (slots_.empty()) return {};
        const Slot& s = slots_.front();
        if (s.index != index + 1 || !s.done || s.error) return {};
        next = s.track;
    }
    if (static_cast<int>(next.corners.size()) < params_.min_features) return {};  // blank: nothing is tracked into it
    return std::async(std::launch::async, [this, index, motion, prev = track, points = cur.keypoints,
                                           next = std::move(next)] {
        const auto start = std::chrono::steady_clock::now();
        TrackAhead a;
        a.index = index + 1;
        a.motion = motion;
        a.matches = track_points(prev, points, next, params_.tracker, predictor(motion, centre()), a.tracked);
        a.ms = ms_since(start);
        return a;
    });
}

void Analyzer::take_ahead(std::future<TrackAhead>& ahead, std::optional<TrackAhead>& into) {
    into.reset();
    if (!ahead.valid()) return;
    try {
        into = ahead.get();
    } catch (...) {
        // The frame's own turn tracks it again, and reports what fails then.
    }
}

void Analyzer::remember(int64_t index, bool blank, Features cur, TrackFrame track, const cv::Mat& gray,
                        const cv::Mat& thumb) {
    if (!blank) {
        // The last frame with texture: what a frame after blank ones is matched
        // against (its descriptors, or with tracking its grey for the fallback).
        if (lk_) ref_gray_ = gray;
        else ref_ = cur;  // shares the descriptor data: features are never modified
        ref_thumb_ = thumb;
        ref_index_ = index;
    }
    prev_ = std::move(cur);
    prev_track_ = std::move(track);
    if (lk_) prev_gray_ = gray;
}

cv::Point2d Analyzer::centre() const {
    // Centred coordinates: the similarity is estimated about the frame centre.
    return {(analysis_size_.width - 1) * 0.5, (analysis_size_.height - 1) * 0.5};
}

Correspondences Analyzer::correspond(int64_t index, const Features& base, bool bridged, bool blank, Features& cur,
                                     const TrackFrame& track, const cv::Mat& gray) {
    const StageClock clock(est_times_.matching);
    const cv::Point2d ca = centre();
    Correspondences m;
    bool full = !lk_;
    if (lk_) {
        if (!blank) m = track_into(index, track, gray, bridged, cur);
        else cur.keypoints.clear();  // nothing to follow on a blank frame
    } else if (params_.match_radius > 0.0 && have_last_motion_ && !bridged) {
        const Similarity back = last_motion_.inverse();
        m = match_guided(base, cur, params_.ratio, params_.match_radius * analysis_size_.width,
                         [&](const cv::Point2f& q) {
                             const cv::Point2d p = back.apply(cv::Point2d(q.x, q.y) - ca) + ca;
                             return cv::Point2f(static_cast<float>(p.x), static_cast<float>(p.y));
                         });
        // A wrong prediction leaves few matches: search everything instead.
        const size_t enough = std::max<size_t>(4 * static_cast<size_t>(params_.ransac.min_inliers), last_matches_ / 2);
        full = m.prev.size() < enough;
    }
    if (full) m = match_ratio(base, cur, params_.ratio);
    return m;
}

namespace {

// Residuals and inliers of every match under `model` (inliers only among the allowed); the inlier count.
int evaluate(const Similarity& model, const std::vector<cv::Point2d>& src, const std::vector<cv::Point2d>& dst,
             const std::vector<uint8_t>& allowed, double t2, FrameAnalysis& r) {
    const size_t n = src.size();
    r.residuals.assign(n, 0.0);
    r.inliers.assign(n, 0);
    int count = 0;
    for (size_t i = 0; i < n; ++i) {
        const cv::Point2d e = dst[i] - model.apply(src[i]);
        r.residuals[i] = std::sqrt(e.dot(e));
        r.inliers[i] = allowed[i] && e.dot(e) < t2;
        count += r.inliers[i];
    }
    return count;
}

// RANSAC over the usable matches only.
RansacResult fit_usable(const MotionModel& model, const std::vector<cv::Point2d>& src,
                        const std::vector<cv::Point2d>& dst, const std::vector<uint8_t>& usable,
                        const RansacParams& params) {
    size_t n_usable = 0;
    for (auto u : usable) n_usable += u;
    if (n_usable == src.size()) return ransac_fit(model, src, dst, params);
    std::vector<cv::Point2d> s2, d2;
    s2.reserve(n_usable);
    d2.reserve(n_usable);
    for (size_t i = 0; i < src.size(); ++i)
        if (usable[i]) {
            s2.push_back(src[i]);
            d2.push_back(dst[i]);
        }
    return ransac_fit(model, s2, d2, params);
}

}  // namespace

cv::Matx33d Analyzer::MotionFit::registration(cv::Point2d ca) const {
    const cv::Matx33d c = plane.use ? plane.H
                                    : cv::Matx33d(model.a, -model.b, model.tx, model.b, model.a, model.ty, 0, 0, 1);
    const cv::Matx33d T(1, 0, ca.x, 0, 1, ca.y, 0, 0, 1), Ti(1, 0, -ca.x, 0, 1, -ca.y, 0, 0, 1);
    return T * c * Ti;
}

Analyzer::MotionFit Analyzer::fit_motion(FrameAnalysis& r, const Features& cur, const MotionExclusion& exclusion) {
    const StageClock clock(est_times_.ransac);
    const cv::Point2d ca = centre();
    const size_t n = r.matches.prev.size();
    MotionFit f;
    f.src.resize(n);
    f.dst.resize(n);
    for (size_t i = 0; i < n; ++i) {
        f.src[i] = r.matches.prev[i] - ca;
        f.dst[i] = r.matches.cur[i] - ca;
    }
    f.t2 = chi2_threshold_sq(params_.ransac.alpha, params_.ransac.sigma);
    // Matches that may be fitted: all of them, or (integrated detection) all
    // but the moving keypoints and those in remembered object regions, as long
    // as enough background remains.
    f.usable = exclusion.fit_mask(r.matches, params_.ransac.min_inliers);
    size_t n_usable = 0;
    for (auto u : f.usable) n_usable += u;
    const RansacResult fit = fit_usable(*model_, f.src, f.dst, f.usable, params_.ransac);
    f.ok = fit.ok;
    f.model = fit.model;
    if (fit.ok || n_usable != n) {
        f.inliers = evaluate(f.model, f.src, f.dst, f.usable, f.t2, r);
    } else {  // as RANSAC left it
        r.inliers = fit.inliers;
        r.residuals = fit.residuals;
        f.inliers = fit.inlier_count;
    }
    // The background's registration for the detector: the similarity, or
    // the ground's homography (plane_fit).
    if (objects_ && fit.ok && registration_ != Registration::Similarity)
        f.plane = plane_fit(f.src, f.dst, f.usable, std::sqrt(f.t2), f.inliers, nullptr);
    if (fit.ok) refit_without_moving(r, cur, exclusion, f);
    return f;
}

void Analyzer::refit_without_moving(FrameAnalysis& r, const Features& cur, const MotionExclusion& exclusion,
                                    MotionFit& f) {
    // Moving candidates under this motion leave the fit; re-fit the rest.
    const size_t n = f.src.size();
    for (int round = 0; round < 2; ++round) {
        const std::vector<uint8_t> cand = exclusion.moving(r.matches, cur, f.registration(centre()),
                                                           f.plane.use ? f.plane.inliers : r.inliers);
        std::vector<uint8_t> mask(n, 0), allowed(n, 0);
        size_t k = 0, changed = 0;
        for (size_t i = 0; i < n; ++i) {
            allowed[i] = f.usable[i] && !cand[i];
            mask[i] = r.inliers[i] && !cand[i];
            k += mask[i];
            changed += r.inliers[i] && cand[i];
        }
        if (changed == 0 || k < static_cast<size_t>(std::max(params_.ransac.min_inliers, model_->min_samples())))
            break;
        Similarity refined;
        if (!model_->fit_least_squares(f.src, f.dst, mask, refined)) break;
        f.model = refined;
        f.inliers = evaluate(f.model, f.src, f.dst, allowed, f.t2, r);
        if (f.plane.use) f.plane = plane_fit(f.src, f.dst, allowed, std::sqrt(f.t2), f.inliers, &cand);
    }
}

void Analyzer::detect(FrameAnalysis& r, int64_t index, const Features& cur, const cv::Mat& gray, bool restart,
                      const MotionFit* fit, bool good) {
    if (!objects_) return;
    const StageClock clock(est_times_.detection);
    FrameDetections fd = restart || !fit
                             ? objects_->process(index, {}, cur, gray, cv::Matx33d::eye(), false, {})
                             : objects_->process(index, r.matches, cur, gray, fit->registration(centre()), good,
                                                 fit->plane.use ? fit->plane.inliers : r.inliers);
    const double fx = double(frame_size_.width) / analysis_size_.width;
    const double fy = double(frame_size_.height) / analysis_size_.height;
    r.moving = std::move(fd.candidate);
    r.thresholds = std::move(fd.thresholds);
    for (const auto& d : fd.detections) r.detections.push_back(scale_box(d.box, fx, fy));
    r.tracks = std::move(fd.tracks);
}

FrameAnalysis Analyzer::estimate(int64_t index, Features cur, TrackFrame track, const cv::Mat& gray,
                                 const cv::Mat& thumb) {
    FrameAnalysis r;
    r.record.index = index;
    ++est_times_.frames;
    // With tracking, a frame's texture is told by its own corners (tracked
    // points may linger on a frame that faded to black).
    const bool blank = lk_ ? static_cast<int>(track.corners.size()) < params_.min_features
                           : static_cast<int>(cur.keypoints.size()) < params_.min_features;
    const bool prev_blank = prev_blank_;
    prev_blank_ = blank;
    const cv::Mat prev_thumb = prev_thumb_;
    prev_thumb_ = thumb;
    if (index == 0) {
        r.record.flags = kFlagFirst;
        r.record.confidence = 1.0;
        if (lk_) cur.keypoints = seed_points(track, params_.tracker);
        auto ahead = track_ahead(index, blank, cur, track, prediction());
        detect(r, index, cur, gray, true, nullptr, false);
        take_ahead(ahead, ahead_);
        remember(index, blank, std::move(cur), std::move(track), gray, thumb);
        return r;
    }
    // After blank frames, match against the last frame with texture instead:
    // the motion across the gap is measured (flag "bridge"), not guessed.
    const bool bridged = prev_blank && ref_index_ && index - *ref_index_ <= params_.max_bridge &&
                         index - *ref_index_ > 1;
    r.matches = correspond(index, bridged ? ref_ : prev_, bridged, blank, cur, track, gray);
    r.record.matches = static_cast<int>(r.matches.prev.size());
    // Bridged matches start from an older frame: nothing is left out, and the
    // detector's chains restart.
    const MotionExclusion& exclusion = bridged || !exclusion_ ? static_cast<const MotionExclusion&>(no_exclusion_)
                                                              : *exclusion_;
    const MotionFit fit = fit_motion(r, cur, exclusion);
    r.record.inliers = fit.inliers;
    const bool ok = fit.ok && fit.inliers >= std::max(params_.ransac.min_inliers, model_->min_samples());
    const bool good = ok && plausible(fit.model) && !blank;
    // A textured frame that matches nothing in a textured frame before it,
    // and looks different, starts another scene: pass 2 restarts the path.
    // (After blank frames: against the last frame with texture.)
    const cv::Mat& before = prev_blank ? ref_thumb_ : prev_thumb;
    const bool cut = !ok && !blank && params_.cut_similarity > 0.0 && !before.empty() &&
                     thumb_correlation(before, thumb) < params_.cut_similarity;
    // The motion the next frame's tracking starts from: this one's, if it
    // becomes the last good motion below.
    const Similarity next_motion = good && !bridged ? fit.model : prediction();
    auto ahead = track_ahead(index, blank, cur, track, next_motion);
    detect(r, index, cur, gray, bridged, &fit, good);
    take_ahead(ahead, ahead_);
    remember(index, blank, std::move(cur), std::move(track), gray, thumb);
    if (cut) {
        r.record.flags |= kFlagCut;
        r.record.confidence = 0.0;
        return r;  // identity motion; the path restarts
    }
    if (!good) {
        r.record.flags |= kFlagFailed;
        if (blank) r.record.flags |= kFlagBlank;
        else if (ok) r.record.flags |= kFlagLarge;
        r.record.confidence = 0.0;
        return r;  // identity motion; pass 2 interpolates across it
    }
    if (bridged) r.record.flags |= kFlagBridge;
    else {
        last_motion_ = fit.model;
        have_last_motion_ = true;
        last_matches_ = r.record.matches;
    }
    record_motion(fit.model, fit.inliers, r.record);
    return r;
}

bool Analyzer::plausible(const Similarity& m) const {
    // Back to full resolution: scale and angle do not change, translation does.
    const double fx = double(frame_size_.width) / analysis_size_.width;
    const double fy = double(frame_size_.height) / analysis_size_.height;
    return std::fabs(m.scale() - 1.0) <= params_.max_scale_change && std::fabs(m.angle()) <= params_.max_rotation &&
           std::fabs(m.tx * fx) <= params_.max_shift * frame_size_.width &&
           std::fabs(m.ty * fy) <= params_.max_shift * frame_size_.height;
}

void Analyzer::record_motion(const Similarity& m, int inlier_count, FrameRecord& rec) const {
    // Back to full resolution: scale and angle do not change, translation does.
    const double fx = double(frame_size_.width) / analysis_size_.width;
    const double fy = double(frame_size_.height) / analysis_size_.height;
    rec.scale = m.scale();
    rec.angle = m.angle();
    rec.tx = m.tx * fx;
    rec.ty = m.ty * fy;
    // Share of matches that agree, damped when there are few of them in absolute terms.
    const double ratio = double(inlier_count) / std::max(1, rec.matches);
    rec.confidence = std::clamp(ratio * std::min(1.0, inlier_count / 40.0), 0.0, 1.0);
}

std::vector<std::vector<ObjectRecord>> Analyzer::finish_objects(int64_t frame_count) {
    std::vector<std::vector<ObjectRecord>> out(static_cast<size_t>(std::max<int64_t>(0, frame_count)));
    if (!objects_) return out;
    {
        // The estimator's last frame is done with the detector.
        std::unique_lock<std::mutex> lock(mutex_);
        result_cv_.wait(lock, [&] { return slots_.empty() && !estimating_; });
    }
    const double fx = double(frame_size_.width) / analysis_size_.width;
    const double fy = double(frame_size_.height) / analysis_size_.height;
    std::vector<FinishedTrack> tracks = objects_->finish();
    for (FinishedTrack& t : tracks) {
        for (const TrackPoint& p : t.points) {
            if (p.frame < 0 || p.frame >= frame_count) continue;
            const cv::Rect2d b = scale_box(p.box, fx, fy);
            ObjectRecord o;
            o.track_id = t.id;
            o.x = b.x;
            o.y = b.y;
            o.w = b.width;
            o.h = b.height;
            o.confidence = p.confidence;
            o.state = p.measured ? ObjectState::Measured : ObjectState::Predicted;
            out[static_cast<size_t>(p.frame)].push_back(o);
        }
        std::vector<TrackPoint>().swap(t.points);  // each track's points become records: hold one copy only
    }
    for (auto& f : out)
        std::sort(f.begin(), f.end(), [](const ObjectRecord& a, const ObjectRecord& b) { return a.track_id < b.track_id; });
    return out;
}

}  // namespace aerostab
