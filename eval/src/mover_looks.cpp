#include "aeroeval/mover_looks.hpp"

namespace aeroeval {
namespace {

struct Paint {
    cv::Vec3f bgr;
    double weight;
};
const Paint kCarPaints[] = {
    {{235, 235, 232}, 0.27}, {{28, 28, 30}, 0.20},   {{170, 168, 165}, 0.16}, {{105, 104, 102}, 0.12},
    {{40, 40, 170}, 0.08},   {{150, 80, 30}, 0.08},  {{60, 70, 40}, 0.03},    {{40, 150, 200}, 0.03},
    {{90, 40, 30}, 0.03},
};
const cv::Vec3f kClothes[] = {
    {40, 40, 180}, {170, 90, 40}, {230, 230, 230}, {30, 30, 30}, {40, 190, 220}, {60, 140, 60}, {120, 120, 120},
    {150, 60, 140},
};

}  // namespace

cv::Vec3f carPaint(Rng& rng) {
    double u = rng.uniform(), acc = 0;
    for (const Paint& p : kCarPaints) {
        acc += p.weight;
        if (u <= acc) return p.bgr;
    }
    return kCarPaints[0].bgr;
}

cv::Vec3f clothesColour(Rng& rng) { return kClothes[int(rng.uniform() * 8.0) % 8]; }

void carBody(SceneObject& o, double len_lo, double len_hi, double s0, Rng& rng) {
    const double len = rng.uniform(len_lo, len_hi);
    o.length = len / s0;
    o.width = len * rng.uniform(0.40, 0.47) / s0;
    o.colour = carPaint(rng);
}

}  // namespace aeroeval
