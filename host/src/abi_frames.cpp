#include "abi_frames.hpp"

#include "pixel_formats.hpp"

#include <cstring>

namespace aerohost {

aerostab_stream_info stream_info(const media::VideoReader& reader, int64_t frames) {
    const media::VideoInfo& vi = reader.info();
    aerostab_stream_info si;
    std::memset(&si, 0, sizeof si);
    si.width = vi.width;
    si.height = vi.height;
    si.pixfmt = abi_format(reader.format());
    if (vi.frame_rate.num > 0 && vi.frame_rate.den > 0) {
        si.fps_num = vi.frame_rate.num;
        si.fps_den = vi.frame_rate.den;
    }
    si.frame_count = frames;
    si.struct_size = sizeof si;
    // AVColorRange 2 = JPEG (full); AVChromaLocation 1..6 = left, center, topleft,
    // top, bottomleft, bottom (the ABI's order, from 0); unspecified = left, the
    // MPEG-2/H.264/HEVC default (MJPEG's decoder says "center" itself).
    si.color_range = vi.color_range == 2 ? AEROSTAB_RANGE_FULL : AEROSTAB_RANGE_LIMITED;
    si.chroma_siting = vi.chroma_location >= 1 && vi.chroma_location <= 6 ? vi.chroma_location - 1 : AEROSTAB_CHROMA_LEFT;
    return si;
}

aerostab_frame make_frame(media::Frame& f, int64_t first_pts, const media::VideoInfo& vi) {
    aerostab_frame af;
    std::memset(&af, 0, sizeof af);
    af.width = f.width;
    af.height = f.height;
    af.pixfmt = abi_format(f.format);
    if (media::is_planar(f.format)) {
        for (int i = 0; i < 3; ++i) {
            af.planes[i] = f.planes[i];
            af.plane_stride[i] = f.plane_stride[i];
        }
    } else {
        af.stride = f.stride;
        af.data = f.data.data();
    }
    af.index = f.index;
    af.timestamp = double(f.pts - first_pts) * vi.time_base.value();  // seconds from the first frame
    af.struct_size = sizeof af;
    return af;
}

}  // namespace aerohost
