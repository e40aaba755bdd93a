// textured_world.hpp — the synthetic ground several plugin and host tests
// film: blurred uniform noise under 150 random discs (corners everywhere,
// nothing periodic, so every view registers uniquely).
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

inline cv::Mat textured_world(int rows, int cols, uint64_t seed) {
    cv::Mat world(rows, cols, CV_8UC3);
    cv::RNG rng(seed);
    rng.fill(world, cv::RNG::UNIFORM, 0, 255);
    cv::GaussianBlur(world, world, cv::Size(0, 0), 2.0);
    for (int i = 0; i < 150; ++i) {
        // One draw per declarator, in the order gcc took them as cv::circle's
        // arguments when the tests were tuned (the colour's last channel first,
        // the radius, then the centre): call arguments are unsequenced.
        const int c2 = rng.uniform(0, 255), c1 = rng.uniform(0, 255), c0 = rng.uniform(0, 255);
        const int radius = rng.uniform(3, 15);
        const int x = rng.uniform(0, cols), y = rng.uniform(0, rows);
        cv::circle(world, {x, y}, radius, cv::Scalar(c0, c1, c2), -1);
    }
    return world;
}
