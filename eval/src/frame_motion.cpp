#include "aeroeval/frame_motion.hpp"

#include "aeroeval/content_mask.hpp"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include <algorithm>
#include <cmath>

namespace aeroeval {

PairMotion estimatePairMotion(const cv::Mat& prev_full, const cv::Mat& cur_full, const FrameMotionOptions& opt) {
    PairMotion r;
    CV_Assert(prev_full.type() == CV_8UC1 && cur_full.type() == CV_8UC1 && prev_full.size() == cur_full.size());
    double f = 1.0;
    cv::Mat prev = prev_full, cur = cur_full;
    const int side = std::max(prev_full.cols, prev_full.rows);
    if (opt.max_side > 0 && side > opt.max_side) {
        f = double(opt.max_side) / side;
        cv::resize(prev_full, prev, cv::Size(), f, f, cv::INTER_AREA);
        cv::resize(cur_full, cur, cv::Size(), f, f, cv::INTER_AREA);
    }
    std::vector<cv::Point2f> p0;
    cv::goodFeaturesToTrack(prev, p0, opt.max_corners, opt.quality, opt.min_distance, contentMask(prev), 3);
    if (p0.size() < 8) return r;
    cv::cornerSubPix(prev, p0, cv::Size(5, 5), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 20, 0.01));
    const cv::Size win(opt.lk_window, opt.lk_window);
    const cv::TermCriteria tc(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 30, 0.005);
    std::vector<cv::Point2f> p1, pb;
    std::vector<uchar> st1, stb;
    std::vector<float> err;
    cv::calcOpticalFlowPyrLK(prev, cur, p0, p1, st1, err, win, opt.lk_levels, tc);
    cv::calcOpticalFlowPyrLK(cur, prev, p1, pb, stb, err, win, opt.lk_levels, tc);
    const cv::Mat cur_mask = contentMask(cur);
    std::vector<cv::Point2f> a, b;
    for (size_t i = 0; i < p0.size(); ++i) {
        if (!st1[i] || !stb[i]) continue;
        if (cv::norm(pb[i] - p0[i]) > opt.fb_max_px) continue;
        const cv::Point q(cvRound(p1[i].x), cvRound(p1[i].y));
        if (q.x < 0 || q.y < 0 || q.x >= cur.cols || q.y >= cur.rows) continue;
        if (!cur_mask.empty() && !cur_mask.at<uchar>(q)) continue;
        // Back to full-resolution pixel-centre coordinates.
        a.emplace_back(float((p0[i].x + 0.5) / f - 0.5), float((p0[i].y + 0.5) / f - 0.5));
        b.emplace_back(float((p1[i].x + 0.5) / f - 0.5), float((p1[i].y + 0.5) / f - 0.5));
    }
    r.tracked = int(a.size());
    if (r.tracked < std::max(3, opt.min_inliers)) return r;
    cv::Mat inl;
    const cv::Mat M = opt.homography
                          ? cv::findHomography(a, b, cv::RANSAC, opt.ransac_px / f, inl, 4000, 0.999)
                          : cv::estimateAffinePartial2D(a, b, inl, cv::RANSAC, opt.ransac_px / f, 4000, 0.999, 20);
    if (M.empty()) return r;
    r.inliers = cv::countNonZero(inl);
    if (r.inliers < opt.min_inliers) return r;
    r.prev_to_cur = fromMat(M);
    r.ok = true;
    return r;
}

void MotionAccumulator::add(const PairMotion& m) {
    if (path_.empty()) addFirst();
    if (m.ok) {
        last_ = m.prev_to_cur;
    } else {
        ++failed_;
    }
    path_.push_back(normalised(last_ * path_.back()));
}

}  // namespace aeroeval
