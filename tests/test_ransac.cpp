#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "aerostab/ransac.hpp"

using namespace aerostab;

TEST(Chi2, MatchesTableValues) {
    // Standard chi-square table: F^-1(0.95; 2) = 5.991, F^-1(0.95; 1) = 3.841, F^-1(0.99; 4) = 13.277.
    EXPECT_NEAR(chi2_quantile(0.95, 2), 5.9915, 1e-4);
    EXPECT_NEAR(chi2_quantile(0.95, 1), 3.8415, 1e-4);
    EXPECT_NEAR(chi2_quantile(0.99, 4), 13.2767, 1e-4);
    EXPECT_NEAR(chi2_quantile(0.99, 2), 9.2103, 1e-4);
    // t^2 = F^-1(alpha) sigma^2 (eq. 10)
    EXPECT_NEAR(chi2_threshold_sq(0.95, 2.0), 4.0 * 5.9915, 1e-3);
}

TEST(RansacIterations, FollowsEquation12) {
    // N = log(1-p) / log(1-w^s): p = 0.99, w = 0.6, s = 2 -> 10.4 -> 11.
    EXPECT_EQ(ransac_iterations(0.99, 0.6, 2, 1000), 11);
    EXPECT_EQ(ransac_iterations(0.99, 0.5, 2, 1000),
              static_cast<int>(std::ceil(std::log(0.01) / std::log(1 - 0.25))));
    EXPECT_EQ(ransac_iterations(0.99, 0.01, 2, 1000), 1000);  // capped
    EXPECT_EQ(ransac_iterations(0.99, 1.0, 2, 1000), 1);
    EXPECT_EQ(ransac_iterations(0.99, 0.0, 2, 1000), 1000);
}

TEST(Ransac, RecoversSimilarityWithNoiseAndOutliers) {
    const int w = 640, h = 480;
    const Similarity truth = Similarity::from_params(1.03, 0.05, 12.5, -7.25);
    std::mt19937 rng(42);
    std::uniform_real_distribution<double> ux(-w / 2.0, w / 2.0), uy(-h / 2.0, h / 2.0);
    std::normal_distribution<double> noise(0.0, 0.2);
    const int n = 1000;
    std::vector<cv::Point2d> src, dst;
    std::vector<bool> planted_inlier;
    for (int i = 0; i < n; ++i) {
        // One draw per declarator, y before x: the order gcc took them in as
        // call arguments (unsequenced; clang takes the other).
        const double py = uy(rng), px = ux(rng);
        const cv::Point2d p(px, py);
        src.push_back(p);
        if (i % 5 < 2) {  // 40% outliers, displaced far beyond the threshold
            const double oy = uy(rng), ox = ux(rng);
            dst.emplace_back(ox, oy);
            planted_inlier.push_back(false);
        } else {
            const double ny = noise(rng), nx = noise(rng);
            dst.push_back(truth.apply(p) + cv::Point2d(nx, ny));
            planted_inlier.push_back(true);
        }
    }
    // Make the random outliers certainly outliers (a random point can land near the truth).
    for (int i = 0; i < n; ++i)
        if (!planted_inlier[i] && cv::norm(dst[i] - truth.apply(src[i])) < 20) dst[i] += cv::Point2d(50, 50);

    RansacParams params;
    params.sigma = 0.2;
    params.alpha = 0.9999;  // keep all genuine inliers: their noise is sigma = 0.2
    const RansacResult r = ransac_fit(SimilarityModel(), src, dst, params);
    ASSERT_TRUE(r.ok);
    EXPECT_LT(corner_distance(r.model, truth, w, h), 0.05);
    int agree = 0;
    for (int i = 0; i < n; ++i) agree += (r.inliers[i] != 0) == planted_inlier[i];
    EXPECT_EQ(agree, n);
    EXPECT_EQ(r.inlier_count, 600);
    EXPECT_LT(r.iterations, 1000);  // adaptive count stopped early (eq. 12 gives ~11 at w=0.6)
}

TEST(Ransac, TooFewCorrespondencesFailsCleanly) {
    const std::vector<cv::Point2d> one{{0, 0}};
    const RansacResult r = ransac_fit(SimilarityModel(), one, one, RansacParams{});
    EXPECT_FALSE(r.ok);
    const std::vector<cv::Point2d> same(20, cv::Point2d(3, 3));  // degenerate: all points identical
    const RansacResult d = ransac_fit(SimilarityModel(), same, same, RansacParams{});
    EXPECT_FALSE(d.ok);
}

TEST(Ransac, TranslationModel) {
    std::vector<cv::Point2d> src, dst;
    for (int i = 0; i < 50; ++i) {
        src.emplace_back(i * 7 % 300 - 150, i * 13 % 200 - 100);
        dst.push_back(src.back() + cv::Point2d(4.5, -2.0));
    }
    const RansacResult r = ransac_fit(TranslationModel(), src, dst, RansacParams{});
    ASSERT_TRUE(r.ok);
    EXPECT_NEAR(r.model.tx, 4.5, 1e-9);
    EXPECT_NEAR(r.model.ty, -2.0, 1e-9);
}
