// decode_report.hpp — what a pass decoded, and the warnings about what it
// could not: decoder warnings (at most 10 shown) and frames lost against
// what the container promised (a clip that ends early, damaged frames).
#pragma once

#include "arguments.hpp"
#include "aerostab_media/media.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace aerohost {

// What a pass decoded: the frame count and where the video ended.
struct Decoded {
    int64_t frames = 0;
    double end = 0.0;  // seconds from the stream's start to the end of the last frame

    void add(const media::Frame& f, const media::VideoInfo& vi);
};

// On stderr unless -q: "aerohost: warning: IN: WHAT" when frames were lost
// (measured against what the container promised).
void report_loss(const Options& o, const media::VideoInfo& vi, const Decoded& d);
// On stderr unless -q: the reader's warnings of pass `pass`.
void report_warnings(const Options& o, const std::vector<std::string>& w, int pass);

}  // namespace aerohost
