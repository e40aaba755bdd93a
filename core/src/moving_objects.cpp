#include "aerostab/moving_objects.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

#include "aerostab/box_geometry.hpp"
#include "aerostab/frame_preparation.hpp"
#include "aerostab/motion_model.hpp"
#include "aerostab/ransac.hpp"
#include "aerostab/region_building.hpp"

namespace aerostab {

void validate(const MovingObjectParams& p) {
    if (p.rule != "robust" && p.rule != "mean")
        throw std::invalid_argument("unknown moving-object threshold rule '" + p.rule + "' (robust|mean)");
    if (p.chain_frames < 1 || p.chain_frames > 64) throw std::invalid_argument("chain_frames must be 1..64");
    if (p.diff_max_lag < 1 || p.diff_max_lag > 200) throw std::invalid_argument("diff_max_lag must be 1..200");
    if (p.scan_lag < 1 || p.scan_lag > p.diff_max_lag) throw std::invalid_argument("scan_lag must be 1..diff_max_lag");
    if (p.parallax_diff_lag < 1 || p.parallax_align < 0 || p.parallax_align > 16 || p.parallax_search_frames < 0)
        throw std::invalid_argument(
            "parallax_diff_lag must be at least 1, parallax_align 0..16 and parallax_search_frames at least 0");
    if (p.patch_after_frames < 0 || p.patch_max_radius < 4 || p.patch_max_radius > 64)
        throw std::invalid_argument("patch_after_frames must be at least 0 and patch_max_radius 4..64");
    if (!(p.robust_k > 0) || !(p.cluster.radius > 0) || p.min_points < 1 || p.tracker.confirm_hits < 1 ||
        p.tracker.max_misses < 0 || !(p.tracker.gate_chi2 > 0))
        throw std::invalid_argument("moving-object parameters out of range");
}

MovingObjectDetector::MovingObjectDetector(const MovingObjectParams& p, cv::Size analysis_size)
    : p_(p), size_(analysis_size), history_(analysis_size), tracker_(p.tracker) {
    validate(p);
    tracker_.set_frame_size(analysis_size);
}

// A coasting track's last measured region is remembered when it covers at
// least this share of the frame (a vehicle 90 px long at 640x480 covers about
// 2%, a car 0.1%).
constexpr double kCoastMemoryShare = 0.01;

// The filtered box lags a large object entering the frame (it grows faster
// than the size model follows), so the detection that measured it is kept
// too; and a coasting track's predicted box can run ahead of a large object
// whose detection was missed, so the region where it was last measured
// stays too, carried by the camera. Neither part may rejoin the background.
// Small movers hold too few of the matches to capture the fit: only a region
// of at least min_area is remembered so.
std::vector<cv::Rect2d> remembered_regions(const std::vector<TrackView>& tracks, const cv::Matx33d& A,
                                           std::map<int, cv::Rect2d>& last_seen, double min_area) {
    std::vector<cv::Rect2d> memory;
    std::map<int, cv::Rect2d> seen;
    for (const auto& t : tracks) {
        if (!t.confirmed && t.hits < 2) continue;
        memory.push_back(t.box);
        if (t.measured) {
            if (t.measurement.area() > 0) memory.push_back(t.measurement);
            const cv::Rect2d r = t.measurement.area() > 0 ? unite(t.box, t.measurement) : t.box;
            if (r.area() >= min_area) seen[t.key] = r;
        } else if (const auto it = last_seen.find(t.key); it != last_seen.end()) {
            const cv::Rect2d r = map_box(A, it->second);
            memory.push_back(r);
            seen[t.key] = r;
        }
    }
    last_seen = std::move(seen);
    return memory;
}

std::vector<uint8_t> MovingObjectDetector::exclusion(const Correspondences& m) const {
    std::vector<uint8_t> out(m.prev.size(), 0);
    for (size_t i = 0; i < m.prev.size(); ++i) {
        const int pk = m.prev_index[i];
        if (pk >= 0 && pk < static_cast<int>(chains_.size()) && chains_[pk].moving) {
            out[i] = 1;
            continue;
        }
        const cv::Point2d e(m.prev[i].x + 0.5, m.prev[i].y + 0.5);
        for (const auto& b : memory_)
            if (inside(grow(b, p_.memory_margin), e)) {
                out[i] = 1;
                break;
            }
    }
    return out;
}

std::vector<uint8_t> MovingObjectDetector::candidates(const Correspondences& m, const Features& cur,
                                                      const cv::Matx33d& registration, const std::vector<uint8_t>& inliers) const {
    return score_residuals(p_, size_, chains_, m, cur, registration, inliers).flag;
}

void MovingObjectDetector::search_tracks(const ResidualScores& sc, std::vector<ObjectDetection>& dets) const {
    const bool depth = shows_parallax(sc);
    // The search keeps the other confirmed tracks (those not overlapping this
    // one by 30 %) out of the box: a person beside a vehicle is not the vehicle.
    const std::vector<TrackView> predicted = tracker_.tracks();
    auto others_of = [&](const TrackView& self) {
        std::vector<cv::Rect2d> o;
        for (const TrackView& t : predicted)
            if (t.confirmed && t.key != self.key && overlap_by_spans(t.box, self.box) <= 0.3) o.push_back(t.box);
        return o;
    };
    const int frames = depth ? std::min(p_.search_frames, p_.parallax_search_frames) : p_.search_frames;
    for (const TrackView& t : predicted) {
        if (!t.confirmed || t.since_keypoints > frames) continue;
        if (std::max(t.box.width, t.box.height) > p_.refine_max_size) continue;
        bool fed = false;
        for (const auto& d : dets) fed = fed || box_iou(d.box, t.box) > 0.05 || overlap_by_spans(d.box, t.box) > 0.3;
        if (fed) continue;
        cv::Rect2d b;
        double strength = 0.0;
        const double speed = std::hypot(t.velocity.x, t.velocity.y);
        if (history_.diff_box(p_, t.box, speed, others_of(t), depth, b, strength) &&
            strength > 1.2 && b.area() <= 4.0 * t.box.area() + 16.0 && 4.0 * b.area() + 16.0 >= t.box.area()) {
            // With depth, raised structure leaves a frame difference too: a
            // track that keypoints no longer feed is not carried onto a
            // patch that moved as structure does (docs/moving_objects.md,
            // "The patch's own motion, with depth").
            if (depth && t.since_keypoints > p_.patch_after_frames &&
                history_.patch_motion(p_, sc.epipole, sc.parallax_sign, b, speed) == PatchMotion::parallax)
                continue;
            ObjectDetection d;
            d.box = b;
            d.refined = true;
            d.score = strength;
            dets.push_back(d);
        }
    }
}

void MovingObjectDetector::scan_frame(std::vector<ObjectDetection>& dets) const {
    std::vector<cv::Rect2d> taken;
    for (const auto& d : dets) taken.push_back(d.box);
    // Tracks fed by keypoints and tracks larger than a scan blob: their
    // own parts are not new objects. Small tracks the scan itself feeds stay open.
    // Their ghosts too: the box swept back over the 2L frames the scan looks at.
    for (const TrackView& t : tracker_.tracks())
        if (t.since_keypoints <= 2 || std::max(t.box.width, t.box.height) > p_.scan_max_side) {
            const cv::Point2d back = t.velocity * (-2.0 * p_.scan_lag);
            taken.push_back(unite(t.box, cv::Rect2d(t.box.x + back.x, t.box.y + back.y, t.box.width, t.box.height)));
        }
    for (const ScanBlob& blob : history_.scan(p_, taken)) {
        ObjectDetection o;
        o.box = blob.box;
        o.refined = true;
        o.points = 0;
        o.score = blob.score;
        dets.push_back(o);
    }
}

namespace {

std::vector<TrackDetection> track_detections(const std::vector<ObjectDetection>& dets) {
    std::vector<TrackDetection> tdets;
    for (const auto& d : dets) {
        TrackDetection t;
        t.box = d.box;
        t.has_velocity = d.has_velocity && d.points >= 1;
        t.velocity = d.velocity;
        t.velocity_sigma = d.velocity_sigma;
        t.keypoints = d.points > 0;
        t.confidence = std::clamp(0.3 + 0.1 * d.points + 0.1 * d.score, 0.0, 1.0);
        tdets.push_back(t);
    }
    return tdets;
}

}  // namespace

std::vector<KeypointChain> MovingObjectDetector::next_chains(const Correspondences& m, const Features& cur,
                                                             const cv::Matx33d& A,
                                                             const std::vector<uint8_t>& moving) const {
    std::vector<KeypointChain> next(cur.keypoints.size());
    const int W = std::max(1, p_.chain_frames);
    for (size_t i = 0; i < m.prev.size(); ++i) {
        const int ck = m.cur_index[i];
        if (ck < 0 || ck >= static_cast<int>(next.size())) continue;
        KeypointChain& c = next[ck];
        c.past.clear();
        c.past.push_back(map_point(A, m.prev[i]));
        const int pk = m.prev_index[i];
        if (pk >= 0 && pk < static_cast<int>(chains_.size()))
            for (const auto& q : chains_[pk].past) {
                if (static_cast<int>(c.past.size()) >= W) break;
                c.past.push_back(map_point(A, q));
            }
        c.moving = moving[i] != 0;
    }
    return next;
}

FrameDetections MovingObjectDetector::process(int64_t index, const Correspondences& m, const Features& cur,
                                              const cv::Mat& gray, const cv::Matx33d& motion, bool motion_ok,
                                              const std::vector<uint8_t>& inliers) {
    FrameDetections out;
    out.candidate.assign(m.prev.size(), 0);
    history_.push(gray, motion, motion_ok, p_.diff_max_lag);
    if (!motion_ok) {  // the chains restart; the tracks stay put
        tracker_.predict(index, cv::Matx33d::eye(), false);
        tracker_.update({});
        out.tracks = tracker_.tracks();
        chains_.assign(cur.keypoints.size(), KeypointChain{});
        memory_.clear();
        last_seen_.clear();
        return out;
    }
    const cv::Matx33d& A = motion;
    const ResidualScores sc = score_residuals(p_, size_, chains_, m, cur, A, inliers);
    out.candidate = sc.flag;
    out.thresholds = sc.thresholds;
    std::vector<ObjectDetection> dets = build_regions(p_, m, cur, sc, history_);

    // Tracking, with a frame-difference search around tracks nothing fed and
    // the scan for movers without keypoints.
    tracker_.predict(index, A, true);
    const bool depth = shows_parallax(sc);
    if (p_.track_search) search_tracks(sc, dets);
    if (p_.scan && p_.refine && (!depth || p_.parallax_scan)) scan_frame(dets);
    tracker_.update(track_detections(dets));
    out.detections = std::move(dets);
    out.tracks = tracker_.tracks();

    memory_ = remembered_regions(out.tracks, A, last_seen_, kCoastMemoryShare * size_.area());
    chains_ = next_chains(m, cur, A, sc.flag);
    return out;
}

// ---------------------------------------------------------------------------

struct StabilizedObjectDetector::Impl {
    MovingObjectParams params;
    cv::Size frame_size, analysis_size;
    std::unique_ptr<FeatureDetector> detector;
    double ratio = 0.8;
    bool register_frames = false;
    SimilarityModel model;
    Features prev;
    std::optional<int64_t> last;  // the previous frame pushed (none before the first)
    MovingObjectDetector objects;
    std::vector<TrackView> last_tracks;
    Impl(const MovingObjectParams& p, cv::Size fs, cv::Size as) : params(p), frame_size(fs), analysis_size(as), objects(p, as) {}
};

StabilizedObjectDetector::StabilizedObjectDetector(const MovingObjectParams& p, cv::Size frame_size, int analysis_width,
                                                   const std::string& detector, const DetectorParams& dp, double ratio,
                                                   const std::string& registration) {
    if (frame_size.width < 1 || frame_size.height < 1) throw std::invalid_argument("frame size must be positive");
    if (registration != "identity" && registration != "similarity")
        throw std::invalid_argument("unknown registration '" + registration + "' (identity|similarity)");
    cv::Size as = frame_size;
    if (analysis_width > 0 && frame_size.width > analysis_width)
        as = {analysis_width,
              std::max(1, static_cast<int>(std::lround(frame_size.height * double(analysis_width) / frame_size.width)))};
    impl_ = std::make_unique<Impl>(p, frame_size, as);
    impl_->detector = make_feature_detector(detector, dp);
    if (!impl_->detector) throw std::invalid_argument("unknown feature detector '" + detector + "'");
    impl_->ratio = ratio;
    impl_->register_frames = registration == "similarity";
    fx_ = double(frame_size.width) / as.width;
    fy_ = double(frame_size.height) / as.height;
}

StabilizedObjectDetector::~StabilizedObjectDetector() = default;

void StabilizedObjectDetector::push(const cv::Mat& frame, int64_t index, const cv::Mat& valid) {
    Impl& s = *impl_;
    if (frame.size() != s.frame_size || frame.depth() != CV_8U) throw std::invalid_argument("frame does not match");
    if (!valid.empty() && (valid.size() != s.frame_size || valid.type() != CV_8U))
        throw std::invalid_argument("valid mask does not match the frame");
    const cv::Mat small = analysis_gray(frame, s.analysis_size);
    Features f = s.detector->detect(small);
    if (!valid.empty()) {
        // Keep the keypoints whose neighbourhood (the descriptor's support) is the frame's own picture.
        cv::Mat v;
        cv::resize(valid, v, s.analysis_size, 0, 0, cv::INTER_AREA);
        cv::erode(v, v, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(7, 7)));
        Features kept;
        kept.norm = f.norm;
        std::vector<int> rows;
        for (size_t i = 0; i < f.keypoints.size(); ++i) {
            const cv::Point p(std::clamp(static_cast<int>(f.keypoints[i].pt.x), 0, v.cols - 1),
                              std::clamp(static_cast<int>(f.keypoints[i].pt.y), 0, v.rows - 1));
            if (v.at<uint8_t>(p) < 255) continue;
            kept.keypoints.push_back(f.keypoints[i]);
            rows.push_back(static_cast<int>(i));
        }
        if (!f.descriptors.empty()) {
            kept.descriptors.create(static_cast<int>(rows.size()), f.descriptors.cols, f.descriptors.type());
            for (size_t r = 0; r < rows.size(); ++r) f.descriptors.row(rows[r]).copyTo(kept.descriptors.row(static_cast<int>(r)));
        }
        f = std::move(kept);
    }
    Correspondences m;
    Similarity motion;
    bool ok = false;
    std::vector<uint8_t> inliers;
    if (s.last && index == *s.last + 1 && !s.prev.keypoints.empty()) {
        m = match_ratio(s.prev, f, s.ratio);
        inliers.assign(m.prev.size(), 1);
        ok = true;
        if (s.register_frames) {
            const cv::Point2d ca((s.analysis_size.width - 1) * 0.5, (s.analysis_size.height - 1) * 0.5);
            std::vector<cv::Point2d> src(m.prev.size()), dst(m.cur.size());
            for (size_t i = 0; i < src.size(); ++i) {
                src[i] = m.prev[i] - ca;
                dst[i] = m.cur[i] - ca;
            }
            const RansacResult fit = ransac_fit(s.model, src, dst, RansacParams{});
            ok = fit.ok;
            motion = fit.model;
            inliers = fit.inliers;
        }
    }
    s.last_tracks = s.objects.process(index, m, f, small, s.objects.pixel(motion), ok, inliers).tracks;
    s.prev = std::move(f);
    s.last = index;
}

std::vector<std::pair<int, cv::Rect2d>> StabilizedObjectDetector::current() const {
    std::vector<std::pair<int, cv::Rect2d>> out;
    for (const TrackView& t : impl_->last_tracks)
        if (t.confirmed && t.travel >= impl_->params.tracker.min_travel)
            out.emplace_back(t.id, scale_box(t.box, fx_, fy_));
    return out;
}

std::vector<FinishedTrack> StabilizedObjectDetector::finish() {
    std::vector<FinishedTrack> t = impl_->objects.finish();
    for (auto& tr : t)
        for (auto& p : tr.points) p.box = scale_box(p.box, fx_, fy_);
    return t;
}

}  // namespace aerostab
