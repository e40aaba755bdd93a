#include "libav_util.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>

extern "C" {
#include <libavutil/display.h>
}

namespace media {

struct VideoReader::Impl {
    std::string path;
    PixelFormat format = PixelFormat::BGR24;
    AVFormatContext* fmt = nullptr;
    AVCodecContext* dec = nullptr;
    AVPacket* pkt = nullptr;
    AVFrame* frame = nullptr;
    SwsContext* sws = nullptr;
    int stream_index = -1;
    VideoInfo info;
    std::vector<std::string> warnings;
    std::vector<PixelFormat> planar_ok;  // planar formats the caller takes as they are
    double convert_seconds = 0.0;
    bool converted = false;  // a frame went through swscale (see as_stored())

    // sws state that sws_setColorspaceDetails was last given
    const SwsContext* sws_configured = nullptr;
    int sws_matrix = -1, sws_full = -1;

    bool flushing = false;   // NULL packet sent
    bool finished = false;   // decoder returned EOF
    int64_t next_index = 0;
    int64_t last_pts = AV_NOPTS_VALUE;
    int64_t last_duration = 0;
    int read_errors = 0;
    int decode_errors = 0;
    bool warned_resize = false;

    ~Impl() {
        sws_freeContext(sws);
        av_frame_free(&frame);
        av_packet_free(&pkt);
        avcodec_free_context(&dec);
        avformat_close_input(&fmt);
    }

    // Once: the stream changed size (its frames are scaled back to info's size).
    void warn_if_resized() {
        if ((frame->width == info.width && frame->height == info.height) || warned_resize) return;
        warned_resize = true;
        warn("frame " + std::to_string(next_index) + ": size changed to " + std::to_string(frame->width) + "x" +
             std::to_string(frame->height) + "; frames are scaled to " + std::to_string(info.width) + "x" +
             std::to_string(info.height));
    }

    void warn(const std::string& text) {
        // Keep the list bounded on badly damaged files.
        if (warnings.size() < 1000) warnings.push_back(text);
        else if (warnings.size() == 1000) warnings.push_back("(further warnings dropped)");
    }

    void open();
    const AVCodec* select_stream();
    void open_decoder(const AVCodec* codec);
    void read_info();
    bool read(Frame& out);
    void convert(Frame& out);
    void deliver_planar(Frame& out);
    void deliver_luma(Frame& out);
};

void VideoReader::Impl::open() {
    int ret = avformat_open_input(&fmt, path.c_str(), nullptr, nullptr);
    if (ret < 0) fail("cannot open", path, ret, "avformat_open_input");
    ret = avformat_find_stream_info(fmt, nullptr);
    if (ret < 0) fail("cannot read stream info of", path, ret, "avformat_find_stream_info");
    open_decoder(select_stream());
    read_info();
}

// The best video stream (not cover art): sets stream_index, returns its decoder.
const AVCodec* VideoReader::Impl::select_stream() {
    const AVCodec* codec = nullptr;
    int ret = av_find_best_stream(fmt, AVMEDIA_TYPE_VIDEO, -1, -1, &codec, 0);
    if (ret >= 0 && (fmt->streams[ret]->disposition & AV_DISPOSITION_ATTACHED_PIC)) {
        // Cover art of an audio file is not a video: look for a real one.
        ret = AVERROR_STREAM_NOT_FOUND;
        codec = nullptr;
        for (unsigned i = 0; i < fmt->nb_streams; ++i) {
            const AVStream* s = fmt->streams[i];
            if (s->codecpar->codec_type == AVMEDIA_TYPE_VIDEO && !(s->disposition & AV_DISPOSITION_ATTACHED_PIC)) {
                codec = avcodec_find_decoder(s->codecpar->codec_id);
                ret = codec ? int(i) : AVERROR_DECODER_NOT_FOUND;
                break;
            }
        }
    }
    if (ret == AVERROR_STREAM_NOT_FOUND) throw Error("no video stream in '" + path + "'");
    if (ret == AVERROR_DECODER_NOT_FOUND) {
        // name the codec we lack
        for (unsigned i = 0; i < fmt->nb_streams; ++i)
            if (fmt->streams[i]->codecpar->codec_type == AVMEDIA_TYPE_VIDEO)
                throw Error("no decoder for the video codec '" +
                            std::string(avcodec_get_name(fmt->streams[i]->codecpar->codec_id)) + "' of '" + path +
                            "' (av_find_best_stream)");
    }
    if (ret < 0) fail("cannot select the video stream of", path, ret, "av_find_best_stream");
    stream_index = ret;

    // Only the video stream is demuxed into packets we look at; skip the rest cheaply.
    for (unsigned i = 0; i < fmt->nb_streams; ++i)
        if (int(i) != stream_index) fmt->streams[i]->discard = AVDISCARD_ALL;
    return codec;
}

void VideoReader::Impl::open_decoder(const AVCodec* codec) {
    const AVStream* st = fmt->streams[stream_index];
    dec = avcodec_alloc_context3(codec);
    if (!dec) fail("cannot decode", path, AVERROR(ENOMEM), "avcodec_alloc_context3");
    int ret = avcodec_parameters_to_context(dec, st->codecpar);
    if (ret < 0) fail("cannot decode", path, ret, "avcodec_parameters_to_context");
    dec->pkt_timebase = st->time_base;
    dec->thread_count = 0;  // auto
    dec->thread_type = FF_THREAD_FRAME | FF_THREAD_SLICE;
    ret = avcodec_open2(dec, codec, nullptr);
    if (ret < 0) fail("cannot open the " + std::string(codec->name) + " decoder for", path, ret, "avcodec_open2");

    pkt = av_packet_alloc();
    frame = av_frame_alloc();
    if (!pkt || !frame) fail("cannot decode", path, AVERROR(ENOMEM), "av_packet_alloc");
}

// What the container says of the stream (VideoInfo), and the output format.
void VideoReader::Impl::read_info() {
    AVStream* st = fmt->streams[stream_index];
    const AVCodecParameters* par = st->codecpar;
    info.width = par->width;
    info.height = par->height;
    if (info.width <= 0 || info.height <= 0)
        throw Error("the video stream of '" + path + "' has no frame size (avformat_find_stream_info)");
    info.time_base = {st->time_base.num, st->time_base.den};
    AVRational fr = valid(st->avg_frame_rate) ? st->avg_frame_rate : st->r_frame_rate;
    if (valid(fr)) info.frame_rate = {fr.num, fr.den};
    else info.frame_rate = {0, 1};
    info.frame_count = st->nb_frames > 0 ? st->nb_frames : -1;
    if (st->duration != AV_NOPTS_VALUE && st->duration > 0)
        info.duration = st->duration * av_q2d(st->time_base);
    else if (fmt->duration != AV_NOPTS_VALUE && fmt->duration > 0)
        info.duration = double(fmt->duration) / AV_TIME_BASE;
    if (st->start_time != AV_NOPTS_VALUE) info.start_time = st->start_time * av_q2d(st->time_base);
    if (st->duration != AV_NOPTS_VALUE && st->duration > 0) {
        info.video_duration = st->duration * av_q2d(st->time_base);
    } else if (const AVDictionaryEntry* e = av_dict_get(st->metadata, "DURATION", nullptr, 0)) {
        // Matroska: "HH:MM:SS.nnnnnnnnn", the end time of the track's last frame
        int h = 0, m = 0;
        double sec = 0;
        if (std::sscanf(e->value, "%d:%d:%lf", &h, &m, &sec) == 3 && h >= 0 && m >= 0 && sec >= 0)
            info.video_duration = std::max(0.0, h * 3600.0 + m * 60.0 + sec - info.start_time);
    }

    size_t sd_size = 0;
    const uint8_t* sd = av_stream_get_side_data(st, AV_PKT_DATA_DISPLAYMATRIX, &sd_size);
    if (sd && sd_size >= 9 * sizeof(int32_t)) {
        info.has_display_matrix = true;
        std::memcpy(info.display_matrix, sd, 9 * sizeof(int32_t));
        double r = av_display_rotation_get(info.display_matrix);
        info.rotation = std::isnan(r) ? 0.0 : r;
        if (info.rotation == 0.0) info.rotation = 0.0;  // no "-0"
    }
    for (unsigned i = 0; i < fmt->nb_streams; ++i)
        if (fmt->streams[i]->codecpar->codec_type == AVMEDIA_TYPE_AUDIO) info.has_audio = true;
    info.codec_name = avcodec_get_name(par->codec_id);
    info.format_name = fmt->iformat->name;

    const std::string fname = info.format_name;
    const bool pipe_demuxer = fname.size() > 5 && fname.compare(fname.size() - 5, 5, "_pipe") == 0;
    if (pipe_demuxer || fname == "image2pipe" ||
        (fname == "image2" && (st->duration == AV_NOPTS_VALUE || st->duration <= 1)))
        info.still_image = true;

    AVRational sar = valid(st->sample_aspect_ratio) ? st->sample_aspect_ratio : par->sample_aspect_ratio;
    if (valid(sar)) info.sample_aspect_ratio = {sar.num, sar.den};
    info.color_space = par->color_space;
    info.color_range = par->color_range;
    info.color_primaries = par->color_primaries;
    info.color_trc = par->color_trc;
    info.chroma_location = par->chroma_location;
    const AVPixelFormat pf = AVPixelFormat(par->format);
    const char* pf_name = av_get_pix_fmt_name(pf);
    info.pix_fmt_name = pf_name ? pf_name : "";
    if (is_jpeg_format(pf)) info.color_range = AVCOL_RANGE_JPEG;
    PixelFormat native;
    if (from_av(pf, native)) {
        info.native_format = native;
        if (std::find(planar_ok.begin(), planar_ok.end(), native) != planar_ok.end()) format = native;
    }
}

// Planar output: the decoder's frame itself when it already has the format
// and size asked for (no copy; `out` keeps a reference to it), else a
// conversion into a buffer of our own.
void VideoReader::Impl::deliver_planar(Frame& out) {
    PlanarLayout l;
    planar_layout(format, l);
    out.width = info.width;
    out.height = info.height;
    out.stride = 0;
    out.format = format;
    out.data.clear();
    PixelFormat got;
    const bool same = from_av(AVPixelFormat(frame->format), got) && got == format && frame->width == info.width &&
                      frame->height == info.height && frame->linesize[0] > 0 && frame->linesize[1] > 0 &&
                      frame->linesize[2] > 0;
    if (same) {
        AVFrame* ref = av_frame_alloc();
        if (!ref) fail("cannot decode", path, AVERROR(ENOMEM), "av_frame_alloc");
        av_frame_move_ref(ref, frame);
        for (int i = 0; i < 3; ++i) {
            out.planes[i] = ref->data[i];
            out.plane_stride[i] = ref->linesize[i];
        }
        out.owner = std::shared_ptr<const void>(ref, [](const void* p) {
            AVFrame* f = static_cast<AVFrame*>(const_cast<void*>(p));
            av_frame_free(&f);
        });
        return;
    }
    converted = true;
    warn_if_resized();
    bool full = frame->color_range == AVCOL_RANGE_JPEG;
    const AVPixelFormat src = dejpeg(AVPixelFormat(frame->format), full);
    const AVPixFmtDescriptor* desc = av_pix_fmt_desc_get(src);
    if (!desc) throw Error("frame of '" + path + "' has an unknown pixel format (av_pix_fmt_desc_get)");
    const auto t0 = std::chrono::steady_clock::now();
    sws = sws_getCachedContext(sws, frame->width, frame->height, src, info.width, info.height, to_av(format),
                               kReaderResizeSwsFlags, nullptr, nullptr, nullptr);
    if (!sws)
        throw Error("cannot convert the pixel format " + std::string(desc->name) + " of '" + path +
                    "' (sws_getCachedContext)");
    // The stream's range is what the caller was told: keep the samples in it.
    const int range = info.color_range == AVCOL_RANGE_JPEG ? 1 : 0;
    const int matrix = matrix_or_guess(frame->colorspace, info.height);
    sws_setColorspaceDetails(sws, sws_getCoefficients(matrix), full ? 1 : 0, sws_getCoefficients(matrix), range, 0,
                             1 << 16, 1 << 16);
    sws_configured = nullptr;  // the packed path must set its own details again
    const int cw = (info.width + (1 << l.shift_x) - 1) >> l.shift_x;
    const int ch = (info.height + (1 << l.shift_y) - 1) >> l.shift_y;
    // 32-byte aligned rows, as FFmpeg's own frames.
    const int ys = (info.width * l.bytes + 31) & ~31, cs = (cw * l.bytes + 31) & ~31;
    auto buf = std::make_shared<std::vector<uint8_t>>(size_t(ys) * info.height + 2 * size_t(cs) * ch + 64);
    uint8_t* base = reinterpret_cast<uint8_t*>((reinterpret_cast<uintptr_t>(buf->data()) + 31) & ~uintptr_t(31));
    uint8_t* dst[4] = {base, base + size_t(ys) * info.height, base + size_t(ys) * info.height + size_t(cs) * ch, nullptr};
    int dst_linesize[4] = {ys, cs, cs, 0};
    const int h = sws_scale(sws, frame->data, frame->linesize, 0, frame->height, dst, dst_linesize);
    if (h <= 0) throw Error("cannot convert a frame of '" + path + "' (sws_scale)");
    convert_seconds += seconds_since(t0);
    for (int i = 0; i < 3; ++i) {
        out.planes[i] = dst[i];
        out.plane_stride[i] = dst_linesize[i];
    }
    out.owner = buf;
}

// GRAY8: the Y plane copied unchanged when the frame stores 8-bit luma as
// its first plane (YUV, yuvj, gray: what ffmpeg's psnr filter compares), else
// converted by swscale; at the frame's own size.
void VideoReader::Impl::deliver_luma(Frame& out) {
    const int w = frame->width, h = frame->height;
    const AVPixFmtDescriptor* d = av_pix_fmt_desc_get(AVPixelFormat(frame->format));
    out.width = w;
    out.height = h;
    out.stride = w;
    out.format = PixelFormat::GRAY8;
    out.data.resize(size_t(w) * size_t(h));
    for (int i = 0; i < 3; ++i) {
        out.planes[i] = nullptr;
        out.plane_stride[i] = 0;
    }
    out.owner.reset();
    const bool direct = d && !(d->flags & AV_PIX_FMT_FLAG_RGB) && !(d->flags & AV_PIX_FMT_FLAG_PAL) &&
                        d->comp[0].plane == 0 && d->comp[0].depth == 8 && d->comp[0].step == 1 && d->comp[0].offset == 0;
    if (direct) {
        for (int r = 0; r < h; ++r)
            std::memcpy(out.data.data() + size_t(r) * size_t(w), frame->data[0] + ptrdiff_t(r) * frame->linesize[0],
                        size_t(w));
        return;
    }
    converted = true;
    const auto t0 = std::chrono::steady_clock::now();
    sws = sws_getCachedContext(sws, w, h, AVPixelFormat(frame->format), w, h, AV_PIX_FMT_GRAY8, SWS_BICUBIC, nullptr,
                               nullptr, nullptr);
    if (!sws)
        throw Error("cannot convert the pixel format " + std::string(d ? d->name : "?") + " of '" + path +
                    "' to gray (sws_getCachedContext)");
    uint8_t* dst[4] = {out.data.data(), nullptr, nullptr, nullptr};
    int dst_stride[4] = {w, 0, 0, 0};
    if (sws_scale(sws, frame->data, frame->linesize, 0, h, dst, dst_stride) <= 0)
        throw Error("cannot convert a frame of '" + path + "' (sws_scale)");
    convert_seconds += seconds_since(t0);
}

void VideoReader::Impl::convert(Frame& out) {
    if (format == PixelFormat::GRAY8) {
        deliver_luma(out);
        return;
    }
    if (is_planar(format)) {
        deliver_planar(out);
        return;
    }
    converted = true;
    const auto t0 = std::chrono::steady_clock::now();
    bool full = frame->color_range == AVCOL_RANGE_JPEG;
    const AVPixelFormat src = dejpeg(AVPixelFormat(frame->format), full);
    const AVPixFmtDescriptor* desc = av_pix_fmt_desc_get(src);
    if (!desc) throw Error("frame of '" + path + "' has an unknown pixel format (av_pix_fmt_desc_get)");

    warn_if_resized();

    const AVPixelFormat dst = to_av(format);
    sws = sws_getCachedContext(sws, frame->width, frame->height, src, info.width, info.height, dst,
                               (frame->width == info.width && frame->height == info.height) ? kReaderSwsFlags
                                                                                            : kReaderResizeSwsFlags,
                               nullptr, nullptr, nullptr);
    if (!sws)
        throw Error("cannot convert the pixel format " + std::string(desc->name) + " of '" + path +
                    "' (sws_getCachedContext)");

    const bool is_rgb = desc->flags & AV_PIX_FMT_FLAG_RGB;
    const bool is_pal = desc->flags & AV_PIX_FMT_FLAG_PAL;
    if (!is_rgb && !is_pal) {
        const bool gray = desc->nb_components <= 2;
        // Untagged gray (e.g. PNG/TIFF gray) is full range; untagged YUV is limited.
        if (frame->color_range == AVCOL_RANGE_UNSPECIFIED && gray) full = true;
        const int matrix = matrix_or_guess(frame->colorspace, info.height);
        if (sws != sws_configured || matrix != sws_matrix || int(full) != sws_full) {
            // Returns -1 only for formats where the matrix means nothing; then the default is right.
            sws_setColorspaceDetails(sws, sws_getCoefficients(matrix), full ? 1 : 0,
                                     sws_getCoefficients(SWS_CS_DEFAULT), 1, 0, 1 << 16, 1 << 16);
            sws_configured = sws;
            sws_matrix = matrix;
            sws_full = full;
        }
    }

    const int bpp = bytes_per_pixel(format);
    out.width = info.width;
    out.height = info.height;
    out.stride = info.width * bpp;
    out.format = format;
    out.data.resize(size_t(out.stride) * size_t(out.height));
    uint8_t* dst_data[4] = {out.data.data(), nullptr, nullptr, nullptr};
    int dst_linesize[4] = {out.stride, 0, 0, 0};
    const int h = sws_scale(sws, frame->data, frame->linesize, 0, frame->height, dst_data, dst_linesize);
    if (h <= 0) throw Error("cannot convert a frame of '" + path + "' (sws_scale)");
    for (int i = 0; i < 3; ++i) {
        out.planes[i] = nullptr;
        out.plane_stride[i] = 0;
    }
    out.owner.reset();
    convert_seconds += seconds_since(t0);
}

bool VideoReader::Impl::read(Frame& out) {
    for (;;) {
        if (finished) return false;
        int ret = avcodec_receive_frame(dec, frame);
        if (ret == 0) {
            decode_errors = 0;
            if (frame->decode_error_flags || (frame->flags & AV_FRAME_FLAG_CORRUPT))
                warn("frame " + std::to_string(next_index) + ": decoded with errors (concealed)");
            int64_t pts = frame->best_effort_timestamp;
            const int64_t dur = frame->pkt_duration;
            convert(out);  // may take the frame's buffers (planar output): read nothing of it after this
            if (pts == AV_NOPTS_VALUE) {
                // No timestamp at all: continue from the previous frame.
                int64_t step = last_duration;
                if (step <= 0 && valid(AVRational{info.frame_rate.num, info.frame_rate.den}))
                    step = av_rescale_q(1, AVRational{info.frame_rate.den, info.frame_rate.num},
                                        AVRational{info.time_base.num, info.time_base.den});
                if (step <= 0) step = 1;
                pts = last_pts == AV_NOPTS_VALUE ? 0 : last_pts + step;
                warn("frame " + std::to_string(next_index) + ": no timestamp, using " + std::to_string(pts));
            }
            out.pts = pts;
            out.duration = dur > 0 ? dur : 0;
            out.index = next_index++;
            last_pts = pts;
            last_duration = out.duration;
            av_frame_unref(frame);
            return true;
        }
        if (ret == AVERROR_EOF) {
            finished = true;
            return false;
        }
        if (ret != AVERROR(EAGAIN)) {
            // A decoding error surfaced on output (frame threads report them here).
            warn("decoding error skipped: " + av_error_text(ret) + " (avcodec_receive_frame)");
            if (++decode_errors > 1000) {
                warn("too many decoding errors in a row; stopping");
                finished = true;
                return false;
            }
            continue;
        }
        if (flushing) {
            // EAGAIN after the flush packet should not happen; do not spin.
            finished = true;
            return false;
        }

        // The decoder wants input.
        ret = av_read_frame(fmt, pkt);
        if (ret < 0) {
            if (ret != AVERROR_EOF) {
                warn("read error: " + av_error_text(ret) + " (av_read_frame)");
                const bool at_end = fmt->pb && avio_feof(fmt->pb);
                if (!at_end && ++read_errors <= 100) continue;
                if (!at_end) warn("too many read errors; treating as the end of the file");
            }
            // End of file: flush, so the frames still inside the decoder come out.
            ret = avcodec_send_packet(dec, nullptr);
            if (ret < 0 && ret != AVERROR_EOF)
                fail("cannot flush the decoder of", path, ret, "avcodec_send_packet");
            flushing = true;
            continue;
        }
        read_errors = 0;
        if (pkt->stream_index != stream_index) {
            av_packet_unref(pkt);
            continue;
        }
        ret = avcodec_send_packet(dec, pkt);
        if (ret < 0 && ret != AVERROR(EAGAIN)) {
            std::string where = pkt->pts != AV_NOPTS_VALUE ? " at pts " + std::to_string(pkt->pts) : "";
            warn("corrupt packet skipped" + where + ": " + av_error_text(ret) + " (avcodec_send_packet)");
            if (ret == AVERROR(ENOMEM)) {
                av_packet_unref(pkt);
                fail("cannot decode", path, ret, "avcodec_send_packet");
            }
        }
        av_packet_unref(pkt);
    }
}

VideoReader::VideoReader(const std::string& path, PixelFormat format, const std::vector<PixelFormat>& planar)
    : impl_(new Impl) {
    impl_->path = path;
    impl_->format = format;
    impl_->planar_ok = planar;
    impl_->open();
}

PixelFormat VideoReader::format() const { return impl_->format; }

double VideoReader::convert_seconds() const { return impl_->convert_seconds; }

bool VideoReader::as_stored() const { return !impl_->converted; }

VideoReader::~VideoReader() = default;

const VideoInfo& VideoReader::info() const { return impl_->info; }

bool VideoReader::read(Frame& out) { return impl_->read(out); }

const std::vector<std::string>& VideoReader::warnings() const { return impl_->warnings; }

}  // namespace media
