// media.cpp — FFmpeg 5.1 (libavformat 59 / libavcodec 59 / libswscale 6 /
// libavutil 57) implementation of media.hpp.
//
// Structure follows FFmpeg's doc/examples (demux_decode.c, encode_video.c,
// remux.c, transcode.c): one send/receive loop for decoding, one for
// encoding, packet timestamps rescaled with av_packet_rescale_ts after the
// header is written, every return code checked and turned into a media::Error
// whose text names the file, the problem (av_strerror) and the libav call.

#include "media.hpp"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/avutil.h>
#include <libavutil/display.h>
#include <libavutil/imgutils.h>
#include <libavutil/log.h>
#include <libavutil/opt.h>
#include <libavutil/pixdesc.h>
#include <libswscale/swscale.h>
}

namespace media {

namespace {

std::string av_error_text(int err) {
    char buf[AV_ERROR_MAX_STRING_SIZE] = {0};
    if (av_strerror(err, buf, sizeof buf) < 0)
        std::snprintf(buf, sizeof buf, "error %d", err);
    return buf;
}

// "WHAT 'FILE': TEXT (CALL)"
[[noreturn]] void fail(const std::string& what, const std::string& file, int err, const char* call) {
    throw Error(what + " '" + file + "': " + av_error_text(err) + " (" + call + ")", err);
}

[[noreturn]] void fail_msg(const std::string& what, const std::string& file, const std::string& text,
                           const char* call) {
    throw Error(what + " '" + file + "': " + text + " (" + call + ")");
}

AVPixelFormat to_av(PixelFormat f) {
    switch (f) {
    case PixelFormat::BGR24: return AV_PIX_FMT_BGR24;
    case PixelFormat::RGBA32: return AV_PIX_FMT_RGBA;
    case PixelFormat::YUV420P: return AV_PIX_FMT_YUV420P;
    case PixelFormat::YUV422P: return AV_PIX_FMT_YUV422P;
    case PixelFormat::YUV444P: return AV_PIX_FMT_YUV444P;
    case PixelFormat::YUV420P10: return AV_PIX_FMT_YUV420P10LE;
    case PixelFormat::YUV422P10: return AV_PIX_FMT_YUV422P10LE;
    case PixelFormat::YUV444P10: return AV_PIX_FMT_YUV444P10LE;
    }
    return AV_PIX_FMT_NONE;
}

// The planar PixelFormat of an FFmpeg format (yuvj* included), if there is one.
bool from_av(AVPixelFormat f, PixelFormat& out) {
    switch (f) {
    case AV_PIX_FMT_YUV420P: case AV_PIX_FMT_YUVJ420P: out = PixelFormat::YUV420P; return true;
    case AV_PIX_FMT_YUV422P: case AV_PIX_FMT_YUVJ422P: out = PixelFormat::YUV422P; return true;
    case AV_PIX_FMT_YUV444P: case AV_PIX_FMT_YUVJ444P: out = PixelFormat::YUV444P; return true;
    case AV_PIX_FMT_YUV420P10LE: out = PixelFormat::YUV420P10; return true;
    case AV_PIX_FMT_YUV422P10LE: out = PixelFormat::YUV422P10; return true;
    case AV_PIX_FMT_YUV444P10LE: out = PixelFormat::YUV444P10; return true;
    default: return false;
    }
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

int bytes_per_pixel(PixelFormat f) { return f == PixelFormat::BGR24 ? 3 : 4; }

bool valid(AVRational r) { return r.num > 0 && r.den > 0; }

bool is_jpeg_format(AVPixelFormat f) {
    return f == AV_PIX_FMT_YUVJ420P || f == AV_PIX_FMT_YUVJ422P || f == AV_PIX_FMT_YUVJ444P ||
           f == AV_PIX_FMT_YUVJ440P || f == AV_PIX_FMT_YUVJ411P;
}

// Matrix assumed for a stream that does not say: what most players do
// (BT.709 for HD, BT.601 for SD). swscale alone would always assume BT.601.
int guess_matrix(int height) { return height >= 720 ? AVCOL_SPC_BT709 : AVCOL_SPC_SMPTE170M; }

// AVColorSpace values are what sws_getCoefficients() indexes by (it maps
// unknown values to its default), exactly as libavfilter's vf_scale does.
int matrix_or_guess(int colorspace, int height) {
    if (colorspace == AVCOL_SPC_UNSPECIFIED || colorspace == AVCOL_SPC_RGB ||
        colorspace == AVCOL_SPC_RESERVED || colorspace < 0 || colorspace >= AVCOL_SPC_NB)
        return guess_matrix(height);
    return colorspace;
}

// yuvj* are the deprecated "full range" aliases; swscale wants the plain
// format plus srcRange=1 (it warns otherwise).
AVPixelFormat dejpeg(AVPixelFormat f, bool& full_range) {
    switch (f) {
    case AV_PIX_FMT_YUVJ420P: full_range = true; return AV_PIX_FMT_YUV420P;
    case AV_PIX_FMT_YUVJ422P: full_range = true; return AV_PIX_FMT_YUV422P;
    case AV_PIX_FMT_YUVJ444P: full_range = true; return AV_PIX_FMT_YUV444P;
    case AV_PIX_FMT_YUVJ440P: full_range = true; return AV_PIX_FMT_YUV440P;
    case AV_PIX_FMT_YUVJ411P: full_range = true; return AV_PIX_FMT_YUV411P;
    default: return f;
    }
}

// swscale flags. Chosen so that YUV -> RGB -> YUV (decode, pass-through,
// encode) loses as little as possible: the reader repeats each chroma sample
// over the pixels it covers (POINT) and the writer averages them back (AREA),
// so unmodified chroma returns exactly; filtering both ways (bicubic up, then
// bicubic down) blurred chroma twice and cost ~10 dB of chroma PSNR on sharp
// content. ACCURATE_RND and FULL_CHR_H_* avoid the low-precision fast paths.
// When the reader has to resize (the stream changed size mid-way) it uses
// bicubic instead.
const int kReaderSwsFlags = SWS_POINT | SWS_ACCURATE_RND | SWS_FULL_CHR_H_INT;
const int kReaderResizeSwsFlags = SWS_BICUBIC | SWS_ACCURATE_RND | SWS_FULL_CHR_H_INT;
const int kWriterSwsFlags = SWS_AREA | SWS_ACCURATE_RND | SWS_FULL_CHR_H_INP;

}  // namespace

bool planar_layout(PixelFormat f, PlanarLayout& out) {
    out = PlanarLayout{};
    switch (f) {
    case PixelFormat::BGR24:
    case PixelFormat::RGBA32: return false;
    case PixelFormat::YUV420P: out.shift_x = out.shift_y = 1; return true;
    case PixelFormat::YUV422P: out.shift_x = 1; return true;
    case PixelFormat::YUV444P: return true;
    case PixelFormat::YUV420P10: out.shift_x = out.shift_y = 1; out.bytes = 2; return true;
    case PixelFormat::YUV422P10: out.shift_x = 1; out.bytes = 2; return true;
    case PixelFormat::YUV444P10: out.bytes = 2; return true;
    }
    return false;
}

const char* pixel_format_name(PixelFormat f) {
    const char* n = av_get_pix_fmt_name(to_av(f));
    return n ? n : "?";
}

// ---------------------------------------------------------------------------
// VideoReader
// ---------------------------------------------------------------------------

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

    void warn(const std::string& text) {
        // Keep the list bounded on badly damaged files.
        if (warnings.size() < 1000) warnings.push_back(text);
        else if (warnings.size() == 1000) warnings.push_back("(further warnings dropped)");
    }

    void open();
    bool read(Frame& out);
    void convert(Frame& out);
    void deliver_planar(Frame& out);
};

void VideoReader::Impl::open() {
    int ret = avformat_open_input(&fmt, path.c_str(), nullptr, nullptr);
    if (ret < 0) fail("cannot open", path, ret, "avformat_open_input");
    ret = avformat_find_stream_info(fmt, nullptr);
    if (ret < 0) fail("cannot read stream info of", path, ret, "avformat_find_stream_info");

    const AVCodec* codec = nullptr;
    ret = av_find_best_stream(fmt, AVMEDIA_TYPE_VIDEO, -1, -1, &codec, 0);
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
    AVStream* st = fmt->streams[stream_index];

    // Only the video stream is demuxed into packets we look at; skip the rest cheaply.
    for (unsigned i = 0; i < fmt->nb_streams; ++i)
        if (int(i) != stream_index) fmt->streams[i]->discard = AVDISCARD_ALL;

    dec = avcodec_alloc_context3(codec);
    if (!dec) fail("cannot decode", path, AVERROR(ENOMEM), "avcodec_alloc_context3");
    ret = avcodec_parameters_to_context(dec, st->codecpar);
    if (ret < 0) fail("cannot decode", path, ret, "avcodec_parameters_to_context");
    dec->pkt_timebase = st->time_base;
    dec->thread_count = 0;  // auto
    dec->thread_type = FF_THREAD_FRAME | FF_THREAD_SLICE;
    ret = avcodec_open2(dec, codec, nullptr);
    if (ret < 0) fail("cannot open the " + std::string(codec->name) + " decoder for", path, ret, "avcodec_open2");

    pkt = av_packet_alloc();
    frame = av_frame_alloc();
    if (!pkt || !frame) fail("cannot decode", path, AVERROR(ENOMEM), "av_packet_alloc");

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
    if ((frame->width != info.width || frame->height != info.height) && !warned_resize) {
        warned_resize = true;
        warn("frame " + std::to_string(next_index) + ": size changed to " + std::to_string(frame->width) + "x" +
             std::to_string(frame->height) + "; frames are scaled to " + std::to_string(info.width) + "x" +
             std::to_string(info.height));
    }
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

void VideoReader::Impl::convert(Frame& out) {
    if (is_planar(format)) {
        deliver_planar(out);
        return;
    }
    const auto t0 = std::chrono::steady_clock::now();
    bool full = frame->color_range == AVCOL_RANGE_JPEG;
    const AVPixelFormat src = dejpeg(AVPixelFormat(frame->format), full);
    const AVPixFmtDescriptor* desc = av_pix_fmt_desc_get(src);
    if (!desc) throw Error("frame of '" + path + "' has an unknown pixel format (av_pix_fmt_desc_get)");

    if ((frame->width != info.width || frame->height != info.height) && !warned_resize) {
        warned_resize = true;
        warn("frame " + std::to_string(next_index) + ": size changed to " + std::to_string(frame->width) + "x" +
             std::to_string(frame->height) + "; frames are scaled to " + std::to_string(info.width) + "x" +
             std::to_string(info.height));
    }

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

VideoReader::~VideoReader() = default;

const VideoInfo& VideoReader::info() const { return impl_->info; }

bool VideoReader::read(Frame& out) { return impl_->read(out); }

const std::vector<std::string>& VideoReader::warnings() const { return impl_->warnings; }

// ---------------------------------------------------------------------------
// VideoWriter
// ---------------------------------------------------------------------------

struct VideoWriter::Impl {
    std::string path;
    WriterOptions opt;
    AVFormatContext* oc = nullptr;
    AVCodecContext* enc = nullptr;
    AVStream* vst = nullptr;
    SwsContext* sws = nullptr;   // input -> encoder format, when they differ
    AVFrame* frame = nullptr;    // the encoder's input
    AVFrame* staging = nullptr;  // planar input in another format than the encoder's (converted by sws)
    AVPacket* pkt = nullptr;
    std::vector<std::string> warnings;
    double convert_seconds = 0.0;
    bool header_written = false;
    bool finished = false;
    int64_t last_pts = AV_NOPTS_VALUE;
    int64_t default_duration = 0;              // one frame at frame_rate, in time_base
    std::map<int64_t, int64_t> durations;      // pts -> duration of frames inside the encoder

    // audio copy
    std::string audio_path;
    AVFormatContext* ia = nullptr;
    std::vector<int> audio_map;  // input stream index -> output stream index, -1 = not copied
    AVPacket* apkt = nullptr;
    bool apkt_pending = false;
    bool audio_eof = true;
    int audio_read_errors = 0;

    ~Impl() {
        // Only reached with the file finished (closed already) or failed (its
        // errors were reported; the caller discards the file).
        if (oc && !(oc->oformat->flags & AVFMT_NOFILE)) avio_closep(&oc->pb);
        avformat_free_context(oc);
        avformat_close_input(&ia);
        sws_freeContext(sws);
        av_frame_free(&frame);
        av_frame_free(&staging);
        av_packet_free(&pkt);
        av_packet_free(&apkt);
        avcodec_free_context(&enc);
    }

    void open();
    int open_encoder(const AVCodec* codec, AVPixelFormat pix_fmt);
    void open_audio();
    void writable(AVFrame* f);
    void send(int64_t pts, int64_t duration);
    void encode(const AVFrame* f);
    void copy_audio(int64_t until, AVRational tb, bool all);
    void check_io(const char* call) {
        if (oc->pb && oc->pb->error < 0) fail("cannot write", path, oc->pb->error, call);
    }
};

void VideoWriter::Impl::open() {
    if (opt.width <= 0 || opt.height <= 0)
        throw Error("cannot write '" + path + "': invalid frame size " + std::to_string(opt.width) + "x" +
                    std::to_string(opt.height));
    if (opt.time_base.num <= 0 || opt.time_base.den <= 0)
        throw Error("cannot write '" + path + "': invalid time base " + std::to_string(opt.time_base.num) + "/" +
                    std::to_string(opt.time_base.den));
    if (opt.crf < 0 || opt.crf > 51)
        throw Error("cannot write '" + path + "': CRF " + std::to_string(opt.crf) + " is outside 0..51");

    int ret = avformat_alloc_output_context2(&oc, nullptr, nullptr, path.c_str());
    if (ret < 0 || !oc) {
        oc = nullptr;
        fail_msg("cannot write", path, "no container format matches the file name extension",
                 "avformat_alloc_output_context2");
    }

    const AVCodec* codec = avcodec_find_encoder_by_name("libx264");
    if (!codec) fail_msg("cannot write", path, "the libx264 encoder is not available", "avcodec_find_encoder_by_name");
    if (avformat_query_codec(oc->oformat, AV_CODEC_ID_H264, FF_COMPLIANCE_NORMAL) == 0)
        fail_msg("cannot write", path, std::string("the container ") + oc->oformat->name + " cannot hold H.264",
                 "avformat_query_codec");

    vst = avformat_new_stream(oc, nullptr);
    if (!vst) fail("cannot write", path, AVERROR(ENOMEM), "avformat_new_stream");

    const AVRational tb{opt.time_base.num, opt.time_base.den};
    const AVRational fr{opt.frame_rate.num, opt.frame_rate.den};
    AVRational sar{opt.sample_aspect_ratio.num, opt.sample_aspect_ratio.den};
    const int matrix = matrix_or_guess(opt.color_space, opt.height);
    const bool full = opt.color_range == AVCOL_RANGE_JPEG;
    // 4:2:0 needs even sizes (4:2:2 an even width); other sizes are coded 4:4:4
    // to keep the exact size (see media.hpp). Planar input keeps its own
    // chroma format and depth when it can.
    PlanarLayout pl;
    const bool planar = planar_layout(opt.format, pl);
    int sx = planar ? pl.shift_x : 1, sy = planar ? pl.shift_y : 1;
    if ((sx && opt.width % 2) || (sy && opt.height % 2)) sx = sy = 0;
    const AVPixelFormat by_chroma[2][3] = {{AV_PIX_FMT_YUV444P, AV_PIX_FMT_YUV422P, AV_PIX_FMT_YUV420P},
                                           {AV_PIX_FMT_YUV444P10LE, AV_PIX_FMT_YUV422P10LE, AV_PIX_FMT_YUV420P10LE}};
    const int chroma = sx && sy ? 2 : sx ? 1 : 0;
    const bool deep = planar && pl.bytes == 2;
    ret = open_encoder(codec, by_chroma[deep][chroma]);
    if (ret < 0 && deep) {
        // A libx264 built for 8 bits only (x264 --bit-depth=8): keep going in 8 bits.
        warnings.push_back(std::string("libx264 cannot encode ") + av_get_pix_fmt_name(by_chroma[1][chroma]) +
                           " here (" + av_error_text(ret) + "); the output is 8-bit " +
                           av_get_pix_fmt_name(by_chroma[0][chroma]));
        ret = open_encoder(codec, by_chroma[0][chroma]);
    }
    if (ret < 0) fail("cannot open the libx264 encoder for", path, ret, "avcodec_open2");

    ret = avcodec_parameters_from_context(vst->codecpar, enc);
    if (ret < 0) fail("cannot write", path, ret, "avcodec_parameters_from_context");
    vst->time_base = tb;  // a wish: the muxer may pick another in avformat_write_header
    if (valid(fr)) vst->avg_frame_rate = fr;
    if (valid(sar)) vst->sample_aspect_ratio = sar;

    if (opt.has_display_matrix) {
        uint8_t* sd = av_stream_new_side_data(vst, AV_PKT_DATA_DISPLAYMATRIX, 9 * sizeof(int32_t));
        if (!sd) fail("cannot write", path, AVERROR(ENOMEM), "av_stream_new_side_data");
        std::memcpy(sd, opt.display_matrix, 9 * sizeof(int32_t));
    }

    if (!opt.copy_audio_from.empty()) open_audio();

    frame = av_frame_alloc();
    pkt = av_packet_alloc();
    if (!frame || !pkt) fail("cannot write", path, AVERROR(ENOMEM), "av_frame_alloc");
    frame->format = enc->pix_fmt;
    frame->width = enc->width;
    frame->height = enc->height;
    ret = av_frame_get_buffer(frame, 0);
    if (ret < 0) fail("cannot write", path, ret, "av_frame_get_buffer");

    if (!planar) {
        sws = sws_getContext(opt.width, opt.height, to_av(opt.format), opt.width, opt.height, enc->pix_fmt,
                             kWriterSwsFlags, nullptr, nullptr, nullptr);
        if (!sws) fail_msg("cannot write", path, "no RGB to YUV conversion", "sws_getContext");
        sws_setColorspaceDetails(sws, sws_getCoefficients(SWS_CS_DEFAULT), 1, sws_getCoefficients(matrix),
                                 full ? 1 : 0, 0, 1 << 16, 1 << 16);
    } else if (to_av(opt.format) != enc->pix_fmt) {
        // Planar input the encoder cannot take as it is (odd size, no 10-bit):
        // the caller renders into `staging`, converted YUV -> YUV in the same range.
        staging = av_frame_alloc();
        if (!staging) fail("cannot write", path, AVERROR(ENOMEM), "av_frame_alloc");
        staging->format = to_av(opt.format);
        staging->width = opt.width;
        staging->height = opt.height;
        ret = av_frame_get_buffer(staging, 0);
        if (ret < 0) fail("cannot write", path, ret, "av_frame_get_buffer");
        sws = sws_getContext(opt.width, opt.height, to_av(opt.format), opt.width, opt.height, enc->pix_fmt,
                             SWS_BICUBIC | SWS_ACCURATE_RND | SWS_FULL_CHR_H_INP, nullptr, nullptr, nullptr);
        if (!sws) fail_msg("cannot write", path, "no conversion to the encoder's pixel format", "sws_getContext");
        sws_setColorspaceDetails(sws, sws_getCoefficients(matrix), full ? 1 : 0, sws_getCoefficients(matrix),
                                 full ? 1 : 0, 0, 1 << 16, 1 << 16);
    }

    if (valid(fr)) default_duration = av_rescale_q(1, av_inv_q(fr), tb);

    // mp4/mov: a first frame after 0 (MPEG-TS sources start at 1.4 s or so) is
    // an initial "empty edit" counted in the movie timescale, 1/1000 s by
    // default, which would move every frame by up to 1 ms. Count it in the
    // video's own time base instead.
    if (tb.num == 1 && oc->priv_data && av_opt_find(oc->priv_data, "movie_timescale", nullptr, 0, 0)) {
        ret = av_opt_set_int(oc->priv_data, "movie_timescale", tb.den, 0);
        if (ret < 0) fail("cannot write", path, ret, "av_opt_set_int(movie_timescale)");
    }

    if (!(oc->oformat->flags & AVFMT_NOFILE)) {
        ret = avio_open(&oc->pb, path.c_str(), AVIO_FLAG_WRITE);
        if (ret < 0) fail("cannot write", path, ret, "avio_open");
    }
    ret = avformat_write_header(oc, nullptr);
    if (ret < 0) fail("cannot write", path, ret, "avformat_write_header");
    header_written = true;
    check_io("avformat_write_header");
}

// A fresh libx264 context for pix_fmt with every option set, opened; returns
// avcodec_open2's result (the context is kept only on success).
int VideoWriter::Impl::open_encoder(const AVCodec* codec, AVPixelFormat pix_fmt) {
    avcodec_free_context(&enc);
    enc = avcodec_alloc_context3(codec);
    if (!enc) fail("cannot write", path, AVERROR(ENOMEM), "avcodec_alloc_context3");
    const AVRational tb{opt.time_base.num, opt.time_base.den};
    const AVRational fr{opt.frame_rate.num, opt.frame_rate.den};
    const AVRational sar{opt.sample_aspect_ratio.num, opt.sample_aspect_ratio.den};
    enc->width = opt.width;
    enc->height = opt.height;
    enc->pix_fmt = pix_fmt;
    enc->time_base = tb;  // the input's time base: pts pass through unchanged
    if (valid(fr)) enc->framerate = fr;
    if (valid(sar)) enc->sample_aspect_ratio = sar;
    const int matrix = matrix_or_guess(opt.color_space, opt.height);
    const bool full = opt.color_range == AVCOL_RANGE_JPEG;
    enc->colorspace = AVColorSpace(matrix);
    enc->color_range = full ? AVCOL_RANGE_JPEG : AVCOL_RANGE_MPEG;
    if (opt.color_primaries >= 0 && opt.color_primaries < AVCOL_PRI_NB)
        enc->color_primaries = AVColorPrimaries(opt.color_primaries);
    if (opt.color_trc >= 0 && opt.color_trc < AVCOL_TRC_NB)
        enc->color_trc = AVColorTransferCharacteristic(opt.color_trc);
    // Planar input is the source's own samples: they sit where the source said.
    if (is_planar(opt.format) && opt.chroma_location > AVCHROMA_LOC_UNSPECIFIED && opt.chroma_location < AVCHROMA_LOC_NB)
        enc->chroma_sample_location = AVChromaLocation(opt.chroma_location);
    if (oc->oformat->flags & AVFMT_GLOBALHEADER) enc->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
    enc->thread_count = 0;

    int ret = av_opt_set(enc->priv_data, "preset", opt.preset.c_str(), 0);
    if (ret < 0) fail_msg("cannot write", path, "unknown x264 preset '" + opt.preset + "'", "av_opt_set");
    ret = av_opt_set_double(enc->priv_data, "crf", opt.crf, 0);
    if (ret < 0) fail("cannot write", path, ret, "av_opt_set(crf)");
    ret = avcodec_open2(enc, codec, nullptr);
    if (ret < 0) avcodec_free_context(&enc);
    return ret;
}

// Makes f writable without copying its old content (which is never read):
// the encoder may still hold the last buffer.
void VideoWriter::Impl::writable(AVFrame* f) {
    if (av_frame_is_writable(f)) return;
    const int format = f->format, w = f->width, h = f->height;
    av_frame_unref(f);
    f->format = format;
    f->width = w;
    f->height = h;
    const int ret = av_frame_get_buffer(f, 0);
    if (ret < 0) fail("cannot encode", path, ret, "av_frame_get_buffer");
}

// Encodes `frame` at pts and copies the audio up to it.
void VideoWriter::Impl::send(int64_t pts, int64_t duration) {
    frame->pts = pts;
    const int64_t dur = duration > 0 ? duration : default_duration;
    frame->pkt_duration = dur;
    if (dur > 0) durations[pts] = dur;
    last_pts = pts;
    encode(frame);
    if (!audio_eof) copy_audio(pts, enc->time_base, false);
    check_io("av_interleaved_write_frame");
}

void VideoWriter::Impl::open_audio() {
    audio_path = opt.copy_audio_from;
    int ret = avformat_open_input(&ia, audio_path.c_str(), nullptr, nullptr);
    if (ret < 0) fail("cannot open", audio_path, ret, "avformat_open_input");
    ret = avformat_find_stream_info(ia, nullptr);
    if (ret < 0) fail("cannot read stream info of", audio_path, ret, "avformat_find_stream_info");
    audio_map.assign(ia->nb_streams, -1);
    for (unsigned i = 0; i < ia->nb_streams; ++i) {
        AVStream* is = ia->streams[i];
        if (is->codecpar->codec_type != AVMEDIA_TYPE_AUDIO) {
            is->discard = AVDISCARD_ALL;
            continue;
        }
        if (avformat_query_codec(oc->oformat, is->codecpar->codec_id, FF_COMPLIANCE_NORMAL) == 0)
            throw Error("cannot write '" + path + "': the audio codec " + avcodec_get_name(is->codecpar->codec_id) +
                        " of '" + audio_path + "' cannot be stored in the " + oc->oformat->name +
                        " container; use an .mkv or .mov output (avformat_query_codec)");
        AVStream* os = avformat_new_stream(oc, nullptr);
        if (!os) fail("cannot write", path, AVERROR(ENOMEM), "avformat_new_stream");
        ret = avcodec_parameters_copy(os->codecpar, is->codecpar);
        if (ret < 0) fail("cannot write", path, ret, "avcodec_parameters_copy");
        os->codecpar->codec_tag = 0;  // let the muxer choose its own tag
        os->time_base = is->time_base;
        os->disposition = is->disposition;
        av_dict_copy(&os->metadata, is->metadata, 0);
        audio_map[i] = os->index;
        audio_eof = false;
    }
    if (audio_eof) avformat_close_input(&ia);  // nothing to copy
    apkt = av_packet_alloc();
    if (!apkt) fail("cannot write", path, AVERROR(ENOMEM), "av_packet_alloc");
}

// Copies audio packets whose time is <= until (in tb), or all that are left.
void VideoWriter::Impl::copy_audio(int64_t until, AVRational tb, bool all) {
    while (!audio_eof) {
        if (!apkt_pending) {
            int ret = av_read_frame(ia, apkt);
            if (ret == AVERROR_EOF) {
                audio_eof = true;
                break;
            }
            if (ret < 0) {
                // A damaged stretch of the source: skip it, as the video reader does.
                if ((ia->pb && avio_feof(ia->pb)) || ++audio_read_errors > 100) {
                    audio_eof = true;
                    break;
                }
                continue;
            }
            audio_read_errors = 0;
            if (apkt->stream_index < 0 || apkt->stream_index >= int(audio_map.size()) ||
                audio_map[apkt->stream_index] < 0) {
                av_packet_unref(apkt);
                continue;
            }
            apkt_pending = true;
        }
        const AVStream* is = ia->streams[apkt->stream_index];
        const int64_t t = apkt->dts != AV_NOPTS_VALUE ? apkt->dts : apkt->pts;
        if (!all && t != AV_NOPTS_VALUE && av_compare_ts(t, is->time_base, until, tb) > 0) break;
        AVStream* os = oc->streams[audio_map[apkt->stream_index]];
        apkt->stream_index = os->index;
        av_packet_rescale_ts(apkt, is->time_base, os->time_base);
        apkt->pos = -1;
        apkt_pending = false;
        int ret = av_interleaved_write_frame(oc, apkt);  // takes the packet, leaves apkt blank
        if (ret < 0) fail("cannot write", path, ret, "av_interleaved_write_frame (audio)");
    }
}

// Sends a frame (NULL = flush) and writes every packet the encoder returns.
void VideoWriter::Impl::encode(const AVFrame* f) {
    int ret = avcodec_send_frame(enc, f);
    if (ret < 0) fail("cannot encode", path, ret, "avcodec_send_frame");
    for (;;) {
        ret = avcodec_receive_packet(enc, pkt);
        if (ret == AVERROR(EAGAIN) || ret == AVERROR_EOF) return;
        if (ret < 0) fail("cannot encode", path, ret, "avcodec_receive_packet");
        if (pkt->duration <= 0) {
            auto it = durations.find(pkt->pts);
            if (it != durations.end()) pkt->duration = it->second;
        }
        durations.erase(pkt->pts);
        pkt->stream_index = vst->index;
        av_packet_rescale_ts(pkt, enc->time_base, vst->time_base);
        ret = av_interleaved_write_frame(oc, pkt);
        if (ret < 0) fail("cannot write", path, ret, "av_interleaved_write_frame");
    }
}

VideoWriter::VideoWriter(const std::string& path, const WriterOptions& options) : impl_(new Impl) {
    impl_->path = path;
    impl_->opt = options;
    impl_->open();
}

VideoWriter::~VideoWriter() = default;

void VideoWriter::write(const uint8_t* data, int stride, int64_t pts, int64_t duration) {
    Impl& w = *impl_;
    if (w.finished) throw Error("cannot write '" + w.path + "': write() after finish()");
    if (is_planar(w.opt.format)) throw Error("cannot write '" + w.path + "': planar frames go through write_planes()");
    if (!data || stride < w.opt.width * bytes_per_pixel(w.opt.format))
        throw Error("cannot write '" + w.path + "': bad frame buffer (stride " + std::to_string(stride) + ")");
    if (w.last_pts != AV_NOPTS_VALUE && pts <= w.last_pts)
        throw Error("cannot write '" + w.path + "': frame pts " + std::to_string(pts) +
                    " is not after the previous " + std::to_string(w.last_pts));
    w.writable(w.frame);
    const auto t0 = std::chrono::steady_clock::now();
    const uint8_t* src[4] = {data, nullptr, nullptr, nullptr};
    const int src_stride[4] = {stride, 0, 0, 0};
    if (sws_scale(w.sws, src, src_stride, 0, w.opt.height, w.frame->data, w.frame->linesize) <= 0)
        throw Error("cannot convert a frame for '" + w.path + "' (sws_scale)");
    w.convert_seconds += seconds_since(t0);
    w.send(pts, duration);
}

VideoWriter::Planes VideoWriter::next_planes() {
    Impl& w = *impl_;
    if (w.finished) throw Error("cannot write '" + w.path + "': next_planes() after finish()");
    if (!is_planar(w.opt.format)) throw Error("cannot write '" + w.path + "': packed frames go through write()");
    AVFrame* f = w.staging ? w.staging : w.frame;
    w.writable(f);
    Planes p;
    for (int i = 0; i < 3; ++i) {
        p.data[i] = f->data[i];
        p.stride[i] = f->linesize[i];
    }
    return p;
}

void VideoWriter::write_planes(int64_t pts, int64_t duration) {
    Impl& w = *impl_;
    if (w.finished) throw Error("cannot write '" + w.path + "': write_planes() after finish()");
    if (!is_planar(w.opt.format)) throw Error("cannot write '" + w.path + "': packed frames go through write()");
    if (w.last_pts != AV_NOPTS_VALUE && pts <= w.last_pts)
        throw Error("cannot write '" + w.path + "': frame pts " + std::to_string(pts) +
                    " is not after the previous " + std::to_string(w.last_pts));
    if (w.staging) {
        w.writable(w.frame);
        const auto t0 = std::chrono::steady_clock::now();
        if (sws_scale(w.sws, w.staging->data, w.staging->linesize, 0, w.opt.height, w.frame->data, w.frame->linesize) <= 0)
            throw Error("cannot convert a frame for '" + w.path + "' (sws_scale)");
        w.convert_seconds += seconds_since(t0);
    }
    w.send(pts, duration);
}

std::string VideoWriter::encoder_format() const {
    const char* n = av_get_pix_fmt_name(impl_->enc->pix_fmt);
    return n ? n : "?";
}

const std::vector<std::string>& VideoWriter::warnings() const { return impl_->warnings; }

double VideoWriter::convert_seconds() const { return impl_->convert_seconds; }

void VideoWriter::finish() {
    Impl& w = *impl_;
    if (w.finished) return;
    w.encode(nullptr);
    w.copy_audio(0, AVRational{1, 1}, true);
    int ret = av_write_trailer(w.oc);
    if (ret < 0) fail("cannot write", w.path, ret, "av_write_trailer");
    w.check_io("av_write_trailer");
    if (!(w.oc->oformat->flags & AVFMT_NOFILE)) {
        // avio_close() flushes but returns only close()'s result: flush first,
        // so that a failing last write is seen.
        avio_flush(w.oc->pb);
        w.check_io("avio_flush");
        ret = avio_closep(&w.oc->pb);
        if (ret < 0) fail("cannot write", w.path, ret, "avio_closep");
    }
    w.finished = true;
}

// ---------------------------------------------------------------------------

std::string output_format_for(const std::string& path) {
    const AVOutputFormat* f = av_guess_format(nullptr, path.c_str(), nullptr);
    if (!f || avformat_query_codec(f, AV_CODEC_ID_H264, FF_COMPLIANCE_NORMAL) == 0) return "";
    return f->name;
}

void check_audio_copy(const std::string& from, const std::string& to) {
    const AVOutputFormat* of = av_guess_format(nullptr, to.c_str(), nullptr);
    if (!of) fail_msg("cannot write", to, "no container format matches the file name extension", "av_guess_format");
    AVFormatContext* ic = nullptr;
    int ret = avformat_open_input(&ic, from.c_str(), nullptr, nullptr);
    if (ret < 0) fail("cannot open", from, ret, "avformat_open_input");
    std::unique_ptr<AVFormatContext*, void (*)(AVFormatContext**)> guard(&ic, avformat_close_input);
    ret = avformat_find_stream_info(ic, nullptr);
    if (ret < 0) fail("cannot read stream info of", from, ret, "avformat_find_stream_info");
    for (unsigned i = 0; i < ic->nb_streams; ++i) {
        const AVCodecParameters* par = ic->streams[i]->codecpar;
        if (par->codec_type == AVMEDIA_TYPE_AUDIO &&
            avformat_query_codec(of, par->codec_id, FF_COMPLIANCE_NORMAL) == 0)
            throw Error("cannot write '" + to + "': the audio codec " + avcodec_get_name(par->codec_id) + " of '" +
                        from + "' cannot be stored in the " + of->name +
                        " container; use an .mkv or .mov output (avformat_query_codec)");
    }
}

void set_log_level(LogLevel level) {
    switch (level) {
    case LogLevel::Quiet: av_log_set_level(AV_LOG_QUIET); break;
    case LogLevel::Error: av_log_set_level(AV_LOG_ERROR); break;
    case LogLevel::Warning: av_log_set_level(AV_LOG_WARNING); break;
    case LogLevel::Info: av_log_set_level(AV_LOG_INFO); break;
    }
}

void keep_picture_properties(const VideoInfo& in, WriterOptions& out) {
    out.has_display_matrix = in.has_display_matrix;
    std::memcpy(out.display_matrix, in.display_matrix, sizeof out.display_matrix);
    out.sample_aspect_ratio = in.sample_aspect_ratio;
    out.color_space = in.color_space;
    out.color_range = in.color_range;
    out.color_primaries = in.color_primaries;
    out.color_trc = in.color_trc;
    out.chroma_location = in.chroma_location;
}

}  // namespace media
