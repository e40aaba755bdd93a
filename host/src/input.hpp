// input.hpp — the input video: checked once before anything runs (exists,
// readable, not a directory or empty), then opened afresh for each pass.
#pragma once

#include "aerostab_media/media.hpp"

#include <memory>
#include <string>
#include <vector>

namespace aerohost {

// Throws Failure (runtime) with what is wrong with `in`.
void check_input(const std::string& in);

// A reader of `in`: the formats in `planar` as they are, every other one
// decoded to BGR24. Throws Failure (runtime) when `in` cannot be read or is a
// still image.
std::unique_ptr<media::VideoReader> open_input(const std::string& in, const std::vector<media::PixelFormat>& planar);

}  // namespace aerohost
