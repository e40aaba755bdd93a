// pass2.hpp — pass 2, render and encode: every frame through the plugin's
// render_frame into the H.264 encoder (media::VideoWriter), into the
// temporary output (renamed by the caller). Planar frames are rendered
// straight into the encoder's own input frame; packed ones into a BGR24
// buffer. Timestamps pass through (made increasing where a damaged input
// repeats them). A plugin with the queued render (render_push/render_pull,
// border=fill fills from later frames) gets the frames pushed and gives
// them back later, in order: each keeps its own pts and duration (a FIFO
// here). --mask writes each output frame's validity mask (render_mask).
#pragma once

#include "arguments.hpp"
#include "decode_report.hpp"
#include "plugin_loader.hpp"
#include "aerostab_media/media.hpp"

#include <cstdint>
#include <string>

namespace aerohost {

// `temp`: the temporary file to write, `out` the name it will get (for
// messages). `expected`: the frames pass 1 decoded (-1 when pass 1 ran in
// another process: then the log's count, from the plugin's "log_frames",
// not the container's, which a damaged file does not live up to); pass 2
// must meet exactly that many frames. Decode warnings are reported by pass 1
// when it ran (pass 2 meets the same ones). `log`: the log's name, for messages.
Decoded run_pass2(const Options& o, const Instance& inst, media::VideoReader& reader, const std::string& temp,
                  const std::string& out, int64_t expected, const std::string& log);

}  // namespace aerohost
