// The static-world test (parallax.hpp) on exact plane-plus-parallax geometry:
// a camera translating over a ground plane with raised points, seen by a
// pinhole camera, with points moving over the ground among them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include <opencv2/imgproc.hpp>

#include "aerostab/parallax.hpp"

using namespace aerostab;

namespace {

struct View {
    cv::Vec3d c;     // camera centre (world), looking straight down (-z) then pitched about x
    double pitch;    // radians from nadir
    double f = 400;  // px
    cv::Point2d pp{320, 240};
    cv::Point2d project(const cv::Vec3d& X) const {
        const cv::Vec3d d = X - c;
        // Camera axes: right = x; down and forward turned by the pitch about x.
        const cv::Vec3d right(1, 0, 0), fwd(0, std::sin(pitch), -std::cos(pitch)), down(0, -std::cos(pitch), -std::sin(pitch));
        const double z = d.dot(fwd);
        return {pp.x + f * d.dot(right) / z, pp.y + f * d.dot(down) / z};
    }
};

// The ground's homography between two views, from four ground points.
cv::Matx33d ground_homography(const View& a, const View& b) {
    std::vector<cv::Point2f> pa, pb;
    for (cv::Vec3d X : {cv::Vec3d(-100, 100, 0), cv::Vec3d(100, 100, 0), cv::Vec3d(100, 300, 0), cv::Vec3d(-100, 300, 0)}) {
        const cv::Point2d u = a.project(X), v = b.project(X);
        pa.emplace_back(float(u.x), float(u.y));
        pb.emplace_back(float(v.x), float(v.y));
    }
    const cv::Mat H = cv::getPerspectiveTransform(pa, pb);
    cv::Matx33d h;
    H.convertTo(cv::Mat(3, 3, CV_64F, h.val), CV_64F);
    return h;
}

cv::Point2d apply(const cv::Matx33d& H, cv::Point2d p) {
    const cv::Vec3d q = H * cv::Vec3d(p.x, p.y, 1);
    return {q[0] / q[2], q[1] / q[2]};
}

struct Scene {
    std::vector<cv::Point2d> warped, cur;
    std::vector<int> kind;  // 0 ground, 1 raised (static), 2 mover
};

// Static points (a share of them raised up to `max_height`) and movers that
// travel `mover_shift` world units over the ground between the two views.
Scene make_scene(const View& a, const View& b, double max_height, int movers, cv::Vec3d mover_shift, double noise,
                 unsigned seed, double ylo = 60, double yhi = 420) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> ux(-220, 220), uy(ylo, yhi), uh(5, max_height), u01(0, 1);
    std::normal_distribution<double> n(0, noise);
    const cv::Matx33d H = ground_homography(a, b);
    Scene s;
    for (int i = 0; i < 400 + movers; ++i) {
        // One draw per declarator, y before x: the order gcc took them in as
        // constructor arguments (unsequenced; clang takes the other).
        const double y = uy(rng), x = ux(rng);
        cv::Vec3d X(x, y, 0);
        int kind = 0;
        if (i >= 400) kind = 2;
        else if (max_height > 0 && u01(rng) < 0.4) kind = 1, X[2] = uh(rng);
        const double ay = n(rng), ax = n(rng);
        const cv::Point2d pa = a.project(X) + cv::Point2d(ax, ay);
        const double by = n(rng), bx = n(rng);
        const cv::Point2d pb = b.project(kind == 2 ? X + mover_shift : X) + cv::Point2d(bx, by);
        s.warped.push_back(apply(H, pa));
        s.cur.push_back(pb);
        s.kind.push_back(kind);
    }
    return s;
}

}  // namespace

TEST(Parallax, StaticStructureLiesOnItsEpipolarLinesMoversDoNot) {
    // Forward flight at 300 units, pitched 45 degrees, 6 units between the views.
    const View a{{0, 0, 300}, 0.785}, b{{0, 6, 300}, 0.785};
    const Scene s = make_scene(a, b, 80, 12, {4, 0, 0}, 0.05, 1);
    const EpipoleFit fit = fit_epipole(s.warped, s.cur, {}, {640, 480}, EpipoleParams{});
    ASSERT_TRUE(fit.ok) << "significant " << fit.significant << " support " << fit.support << " cells " << fit.cells;
    double worst_static = 0, least_mover = 1e9, most_parallax = 0;
    for (size_t i = 0; i < s.cur.size(); ++i) {
        const ParallaxSplit sp = split_residual(fit.e, s.warped[i], s.cur[i]);
        if (s.kind[i] == 2) least_mover = std::min(least_mover, sp.across);
        else worst_static = std::max(worst_static, sp.across), most_parallax = std::max(most_parallax, std::fabs(sp.along));
    }
    // Raised points move several pixels along their lines, a fraction of a pixel across them.
    EXPECT_GT(most_parallax, 3.0);
    EXPECT_LT(worst_static, 0.5);
    // The movers cross the flight direction: several pixels across.
    EXPECT_GT(least_mover, 2.0);
}

TEST(Parallax, EpipoleAtInfinityForSidewaysFlight) {
    const View a{{0, 0, 300}, 0.0}, b{{10, 0, 300}, 0.0};  // nadir, sideways: every parallax is parallel
    const Scene s = make_scene(a, b, 80, 0, {0, 0, 0}, 0.05, 2, -170, 170);  // the nadir view's footprint
    const EpipoleFit fit = fit_epipole(s.warped, s.cur, {}, {640, 480}, EpipoleParams{});
    ASSERT_TRUE(fit.ok);
    EXPECT_LT(std::fabs(fit.e[2]), 1e-3 * std::hypot(fit.e[0], fit.e[1]));
    EXPECT_GT(std::fabs(fit.e[0]), 100 * std::fabs(fit.e[1]));  // along x
}

TEST(Parallax, AFlatSceneWithMoversShowsNoParallax) {
    // No raised structure: only the movers leave residuals, and they are a
    // few percent of the points, so no epipole is declared and the ordinary
    // residual test applies.
    const View a{{0, 0, 300}, 0.6}, b{{0, 6, 300}, 0.6};
    const Scene s = make_scene(a, b, 0, 30, {3, 0, 0}, 0.05, 3);
    const EpipoleFit fit = fit_epipole(s.warped, s.cur, {}, {640, 480}, EpipoleParams{});
    EXPECT_FALSE(fit.ok);
    EXPECT_FALSE(fit.tried);
    EXPECT_LE(fit.significant, 30);
}

TEST(Parallax, SplitOfAResidual) {
    // Epipole at (100, 0): a point at (0, 0) moving to (-2, 1) has moved 2
    // away from the epipole along its line and 1 across it.
    const ParallaxSplit sp = split_residual(cv::Vec3d(100, 0, 1), {0, 0}, {-2, 1});
    EXPECT_NEAR(sp.along, -2.0, 1e-12);
    EXPECT_NEAR(sp.across, 1.0, 1e-12);
    // At infinity along y.
    const ParallaxSplit si = split_residual(cv::Vec3d(0, 1, 0), {5, 5}, {5.5, 8});
    EXPECT_NEAR(si.along, 3.0, 1e-12);
    EXPECT_NEAR(si.across, 0.5, 1e-12);
}

TEST(Parallax, OneLargeMoverIsNotParallax) {
    // A flat scene where a third of the points belong to one large object
    // driving across: its residuals are all alike, so no epipole is declared
    // (it would have passed for parallax with an epipole at infinity).
    const View a{{0, 0, 300}, 0.0}, b{{0, 0, 300}, 0.0};
    Scene s = make_scene(a, b, 0, 0, {0, 0, 0}, 0.05, 4, -170, 170);
    for (size_t i = 0; i < s.cur.size(); i += 3) s.cur[i] += cv::Point2d(6.0, 1.0);
    const EpipoleFit fit = fit_epipole(s.warped, s.cur, {}, {640, 480}, EpipoleParams{});
    EXPECT_TRUE(fit.tried);
    EXPECT_TRUE(fit.coherent);
    EXPECT_FALSE(fit.ok);
}

TEST(Parallax, ARegistrationOffByPerspectiveIsExplainedByTheFundamentalMatrix) {
    // The forward flight of the first test, but the ground registered with a
    // little perspective left over (as a similarity leaves it when an
    // orbiting camera turns): the static residuals no longer meet in one
    // epipole. The two views' fundamental matrix does not depend on the
    // registration, so it still explains them, and the movers stay across.
    const View a{{0, 0, 300}, 0.785}, b{{0, 6, 300}, 0.785};
    Scene s = make_scene(a, b, 80, 12, {4, 0, 0}, 0.05, 1);
    // Turned by 0.8 degrees about the frame's centre, with a slight tilt: 2-4 px at the edges.
    const double t = 0.8 * CV_PI / 180, ct = std::cos(t), st = std::sin(t);
    const cv::Matx33d to(1, 0, 320, 0, 1, 240, 0, 0, 1), from(1, 0, -320, 0, 1, -240, 0, 0, 1);
    const cv::Matx33d off = to * cv::Matx33d(ct, -st, 0, st, ct, 0, 1e-5, 1e-5, 1) * from;
    for (cv::Point2d& w : s.warped) w = apply(off, w);
    const EpipoleFit epipole = fit_epipole(s.warped, s.cur, {}, {640, 480}, EpipoleParams{});
    EXPECT_TRUE(epipole.tried);
    EXPECT_FALSE(epipole.ok) << "significant " << epipole.significant << " support " << epipole.support << " cells " << epipole.cells << " e " << epipole.e;
    const EpipoleFit fit = fit_fundamental(s.warped, s.cur, {640, 480}, EpipoleParams{});
    ASSERT_TRUE(fit.ok) << "significant " << fit.significant << " support " << fit.support << " cells " << fit.cells;
    EXPECT_TRUE(fit.general);
    std::vector<double> statics;
    double least_mover = 1e9;
    for (size_t i = 0; i < s.cur.size(); ++i) {
        const ParallaxSplit sp = split_residual(fit, s.warped[i], s.cur[i]);
        if (s.kind[i] == 2) least_mover = std::min(least_mover, sp.across);
        else statics.push_back(sp.across);
    }
    std::sort(statics.begin(), statics.end());
    EXPECT_LT(statics[statics.size() * 99 / 100], 0.5);
    EXPECT_GT(least_mover, 1.5);
}
