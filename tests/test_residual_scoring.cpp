// The residual test of moving_objects.hpp (residual_scoring.hpp) on exact
// keypoint chains: static points whose registration leaves a steady error that
// grows towards the frame's edges (a little perspective a similarity cannot
// follow), and movers among them.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "aerostab/moving_objects.hpp"
#include "aerostab/residual_scoring.hpp"

using namespace aerostab;

namespace {

struct Chains {
    Correspondences m;
    Features cur;
    std::vector<KeypointChain> chains;
    std::vector<uint8_t> inliers;
    std::vector<int> kind;  // 0 static, 1 mover
};

// Frames 0..8 of points moving at `v(p)` px a frame, with 0.05 px of noise;
// the registration is the identity, so v is the residual. Frame 8 is current.
template <class Velocity>
void add_point(Chains& c, cv::Point2d p0, Velocity v, int kind, std::mt19937& rng) {
    std::normal_distribution<double> noise(0.0, 0.05);
    auto at = [&](int t) { return p0 + v(p0) * t + cv::Point2d(noise(rng), noise(rng)); };
    const int i = static_cast<int>(c.m.cur.size());
    c.m.cur.push_back(at(8));
    c.m.prev.push_back(at(7));
    c.m.prev_index.push_back(i);
    c.m.cur_index.push_back(i);
    KeypointChain ch;
    for (int t = 6; t >= 0; --t) ch.past.push_back(at(t));  // k-2, k-3, ... in frame k-1's pixels
    c.chains.push_back(ch);
    cv::KeyPoint kp;
    kp.pt = cv::Point2f(c.m.cur.back());
    kp.size = 3.0f;  // under noise_size_ref: unit noise
    c.cur.keypoints.push_back(kp);
    c.inliers.push_back(kind == 0);
    c.kind.push_back(kind);
}

// A static grid whose registration error grows over the last 90 px towards
// the frame's edges: each point keeps a steady error of its own (a little
// perspective or lens distortion that a similarity cannot follow) of 0.02 px
// a frame inside, up to 0.52 at the edge, in a random direction.
// Movers at 1.5 px a frame: four in the middle, four near the left edge.
Chains edge_error_scene() {
    const cv::Size size(480, 360);
    std::mt19937 rng(7);
    std::normal_distribution<double> unit(0.0, 1.0);
    auto error_at = [&](cv::Point2d p) {
        const double edge = std::min({p.x, p.y, size.width - p.x, size.height - p.y});
        return (0.02 + 0.5 * std::max(0.0, 1.0 - edge / 90.0)) * cv::Point2d(unit(rng), unit(rng));
    };
    Chains s;
    for (double y = 8; y < size.height; y += 12)
        for (double x = 8; x < size.width; x += 12) {
            const cv::Point2d v = error_at({x, y});
            add_point(s, {x, y}, [v](cv::Point2d) { return v; }, 0, rng);
        }
    for (cv::Point2d p : {cv::Point2d(200, 170), cv::Point2d(204, 176), cv::Point2d(209, 171), cv::Point2d(206, 166),
                          cv::Point2d(12, 160), cv::Point2d(16, 166), cv::Point2d(11, 171), cv::Point2d(18, 175)}) {
        const cv::Point2d v = error_at(p) + cv::Point2d(1.5, 0.0);
        add_point(s, p, [v](cv::Point2d) { return v; }, 1, rng);
    }
    return s;
}

struct Flagged {
    int static_edge = 0, static_total = 0, movers = 0;
};

Flagged flagged(const Chains& s, const MovingObjectParams& p) {
    const cv::Size size(480, 360);
    const ResidualScores sc = score_residuals(p, size, s.chains, s.m, s.cur, cv::Matx33d::eye(), s.inliers);
    Flagged f;
    for (size_t i = 0; i < s.kind.size(); ++i) {
        if (!sc.flag[i]) continue;
        if (s.kind[i] == 1) {
            ++f.movers;
            continue;
        }
        ++f.static_total;
        const cv::Point2d q = s.m.cur[i];
        if (std::min({q.x, q.y, size.width - q.x, size.height - q.y}) < 40) ++f.static_edge;
    }
    return f;
}

}  // namespace

TEST(ResidualScoring, StaticPointsNearTheEdgeAreJudgedByTheirOwnCell) {
    const Chains s = edge_error_scene();
    MovingObjectParams p;
    p.parallax = false;  // the thresholds alone (the field has no epipole anyway)

    MovingObjectParams one = p;
    one.cell_min_samples = 0;  // one threshold per window
    const Flagged before = flagged(s, one);
    const Flagged after = flagged(s, p);
    std::printf("[ figures  ] static points flagged (near the edge): one threshold %d (%d), per cell %d (%d); "
                "movers %d / %d of 8\n",
                before.static_total, before.static_edge, after.static_total, after.static_edge, before.movers,
                after.movers);
    // One level for the frame calls the edge's static points moving...
    EXPECT_GE(before.static_edge, 20);
    // ...a level per cell calls fewer than half as many (the rest: the tail
    // of a border cell, whose inner part is quiet), and still finds every
    // mover, the ones at the edge too.
    EXPECT_LE(2 * after.static_total, before.static_total);
    EXPECT_EQ(after.movers, 8);
    EXPECT_EQ(before.movers, 8);
}
