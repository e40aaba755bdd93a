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
    for (int i = 0; i < 150; ++i)
        cv::circle(world, {rng.uniform(0, cols), rng.uniform(0, rows)}, rng.uniform(3, 15),
                   cv::Scalar(rng.uniform(0, 255), rng.uniform(0, 255), rng.uniform(0, 255)), -1);
    return world;
}
