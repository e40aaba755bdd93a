// rng.hpp — a deterministic random source for the synthetic clips.
//
// std::mt19937 is fully specified by the standard, but std::uniform_real_
// distribution / std::normal_distribution are not (their algorithms differ
// between standard libraries), so the distributions are implemented here:
// the same seed gives the same numbers with any compiler and library.
//
// Draw order: two draws in one expression (the arguments of a call or a
// constructor, the operands of + or *) are unsequenced in C++, and gcc and
// clang evaluate call arguments in opposite orders, so each draw is a
// declarator or a statement of its own. Where a point is drawn y before x (or
// a colour's last channel first), that is the order gcc gave those arguments
// when the scenes were made: kept, so that each seed still gives its clip.
#pragma once

#include <cstdint>
#include <random>

namespace aeroeval {

class Rng {
public:
    explicit Rng(uint64_t seed);

    uint32_t bits() { return gen_(); }
    // Uniform in the open interval (0, 1): (k + 0.5) / 2^32.
    double uniform();
    double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
    // Standard normal, Box-Muller (both values of a pair are used).
    double normal();
    double normal(double mean, double sigma) { return mean + sigma * normal(); }

private:
    std::mt19937 gen_;
    bool have_spare_ = false;
    double spare_ = 0.0;
};

// A well-mixed 64-bit value from a seed and a stream index (splitmix64), so
// that independent streams (one per frame, per axis...) can be derived from
// one user seed without correlations.
uint64_t mixSeed(uint64_t seed, uint64_t stream);

}  // namespace aeroeval
