#include "aerostab/point_tracker.hpp"

#include <algorithm>

#include <opencv2/features2d.hpp>
#include <opencv2/video/tracking.hpp>

namespace aerostab {

namespace {

// Points by position, in cells of min_distance: "which point is this
// close?" in constant time.
class Occupancy {
public:
    Occupancy(cv::Size size, double d) : d_(std::max(1.0, d)) {
        cols_ = static_cast<int>(size.width / d_) + 1;
        rows_ = static_cast<int>(size.height / d_) + 1;
        cells_.assign(static_cast<size_t>(cols_) * rows_, {});
    }
    // Index of a point within d of p for which `usable` holds, or -1.
    template <class Usable>
    int find(const cv::Point2f& p, const std::vector<cv::KeyPoint>& pts, Usable usable) const {
        const int cx = cell(p.x, cols_), cy = cell(p.y, rows_);
        for (int y = std::max(0, cy - 1); y <= std::min(rows_ - 1, cy + 1); ++y)
            for (int x = std::max(0, cx - 1); x <= std::min(cols_ - 1, cx + 1); ++x)
                for (int i : cells_[static_cast<size_t>(y) * cols_ + x]) {
                    const cv::Point2f e = p - pts[i].pt;
                    if (e.dot(e) < d_ * d_ && usable(i)) return i;
                }
        return -1;
    }
    void add(const cv::Point2f& p, int index) {
        cells_[static_cast<size_t>(cell(p.y, rows_)) * cols_ + cell(p.x, cols_)].push_back(index);
    }

private:
    int cell(float v, int n) const { return std::clamp(static_cast<int>(v / d_), 0, n - 1); }
    double d_;
    int cols_ = 1, rows_ = 1;
    std::vector<std::vector<int>> cells_;
};

// The points carried into the next frame are the frame's best corners, as
// a fresh detection would give (a mover that enters gets points at once),
// but a corner that a tracked point already sits on keeps that point, and
// with it the history the moving-object test needs. Tracked points that sit
// on none of them are not carried on (class_id -1): they stay in `points`
// for this frame's correspondences only.
void refresh(const TrackFrame& f, const PointTrackerParams& p, cv::Size size, std::vector<cv::KeyPoint>& points) {
    const int tracked = static_cast<int>(points.size());
    Occupancy occ(size, p.min_distance);
    for (int i = 0; i < tracked; ++i) {
        points[i].class_id = -1;
        occ.add(points[i].pt, i);
    }
    int taken = 0;
    for (const cv::KeyPoint& c : f.corners) {
        if (taken >= p.points) break;
        const int i = occ.find(c.pt, points, [&](int j) { return j < tracked && points[j].class_id < 0; });
        if (i >= 0) {
            points[i].class_id = 0;
        } else {
            if (occ.find(c.pt, points, [](int) { return true; }) >= 0) continue;  // next to a point taken already
            cv::KeyPoint k = c;
            k.size = static_cast<float>(p.point_size);
            k.class_id = 0;
            points.push_back(k);
            occ.add(k.pt, static_cast<int>(points.size()) - 1);
        }
        ++taken;
    }
}

}  // namespace

TrackFrame prepare_track_frame(const cv::Mat& gray, const PointTrackerParams& p) {
    TrackFrame f;
    cv::buildOpticalFlowPyramid(gray, f.pyramid, cv::Size(p.window, p.window), p.levels);
    // Shi-Tomasi corners are the points LK tracks best (Shi and Tomasi, "Good
    // features to track"); a few times the budget, so the spread can choose.
    auto gftt = cv::GFTTDetector::create(4 * p.points, 0.01, p.min_distance, 3);
    std::vector<cv::KeyPoint> kps;
    gftt->detect(gray, kps);
    kps.erase(std::remove_if(kps.begin(), kps.end(),
                             [&](const cv::KeyPoint& k) { return k.response < p.min_corner_strength; }),
              kps.end());
    f.corners.reserve(kps.size());
    for (int i : spread_order(kps, gray.size(), p.grid_cols)) f.corners.push_back(kps[i]);
    return f;
}

std::vector<cv::KeyPoint> seed_points(const TrackFrame& f, const PointTrackerParams& p) {
    std::vector<cv::KeyPoint> pts;
    if (!f.pyramid.empty()) refresh(f, p, f.pyramid[0].size(), pts);
    return pts;
}

Correspondences track_points(const TrackFrame& prev, const std::vector<cv::KeyPoint>& prev_points,
                             const TrackFrame& cur, const PointTrackerParams& p,
                             const std::function<cv::Point2f(const cv::Point2f&)>& predict,
                             std::vector<cv::KeyPoint>& tracked) {
    Correspondences m;
    tracked.clear();
    if (prev.pyramid.empty() || cur.pyramid.empty()) return m;
    const cv::Size size = cur.pyramid[0].size();
    std::vector<int> carried;
    for (size_t i = 0; i < prev_points.size(); ++i)
        if (prev_points[i].class_id >= 0) carried.push_back(static_cast<int>(i));
    const size_t n = carried.size();
    if (n > 0) {
        std::vector<cv::Point2f> from(n), to(n), back;
        for (size_t i = 0; i < n; ++i) {
            from[i] = prev_points[carried[i]].pt;
            to[i] = predict(from[i]);
        }
        const cv::Size win(p.window, p.window);
        const cv::TermCriteria term(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 20, 0.03);
        std::vector<uchar> st, st_back;
        std::vector<float> err, err_back;
        cv::calcOpticalFlowPyrLK(prev.pyramid, cur.pyramid, from, to, st, err, win, p.levels, term,
                                 cv::OPTFLOW_USE_INITIAL_FLOW);
        // Tracking back must land where the point started: a track that slid
        // along an edge or onto another texture does not (Kalal, Mikolajczyk
        // and Matas, "Forward-backward error", 2010). Such a track would
        // otherwise look like a moving object.
        back = from;
        cv::calcOpticalFlowPyrLK(cur.pyramid, prev.pyramid, to, back, st_back, err_back, win, p.levels, term,
                                 cv::OPTFLOW_USE_INITIAL_FLOW);
        const double fb2 = p.max_fb_error * p.max_fb_error;
        for (size_t i = 0; i < n; ++i) {
            if (!st[i] || !st_back[i]) continue;
            const cv::Point2f e = back[i] - from[i];
            if (e.dot(e) > fb2) continue;
            if (to[i].x < 0 || to[i].y < 0 || to[i].x > size.width - 1 || to[i].y > size.height - 1) continue;
            m.prev.emplace_back(from[i].x, from[i].y);
            m.cur.emplace_back(to[i].x, to[i].y);
            m.prev_index.push_back(carried[i]);
            m.cur_index.push_back(static_cast<int>(tracked.size()));
            cv::KeyPoint k = prev_points[carried[i]];
            k.pt = to[i];
            tracked.push_back(k);
        }
    }
    refresh(cur, p, size, tracked);
    return m;
}

}  // namespace aerostab
