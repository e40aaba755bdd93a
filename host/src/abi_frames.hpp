// abi_frames.hpp — the media library's stream and frames as the ABI's
// aerostab_stream_info and aerostab_frame. Planar frames are handed over as
// the decoder's planes (no copy), packed ones as BGR24 rows.
#pragma once

#include "aerostab_plugin.h"
#include "aerostab_media/media.hpp"

#include <cstdint>

namespace aerohost {

// frames: the count the plugin is told (a hint for pass 1: the container's
// claim, which a damaged file may not live up to; for pass 2 the exact count
// of pass 1 in this process, or -1: the log knows it).
aerostab_stream_info stream_info(const media::VideoReader& reader, int64_t frames);

// `f` as the ABI's frame; its timestamp is in seconds from the first frame (pts `first_pts`).
aerostab_frame make_frame(media::Frame& f, int64_t first_pts, const media::VideoInfo& vi);

}  // namespace aerohost
