#include "libav_util.hpp"

#include <cerrno>
#include <cstring>
#include <map>

extern "C" {
#include <libavutil/opt.h>
}

namespace media {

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
    void check_options() const;
    void open_video_stream(const AVCodec* codec);
    void prepare_frames();
    void open_file();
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
    check_options();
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
    open_video_stream(codec);
    if (!opt.copy_audio_from.empty()) open_audio();
    prepare_frames();
    open_file();
}

void VideoWriter::Impl::check_options() const {
    if (opt.format == PixelFormat::GRAY8) throw Error("cannot write '" + path + "': GRAY8 is a reading format only");
    if (opt.width <= 0 || opt.height <= 0)
        throw Error("cannot write '" + path + "': invalid frame size " + std::to_string(opt.width) + "x" +
                    std::to_string(opt.height));
    if (opt.time_base.num <= 0 || opt.time_base.den <= 0)
        throw Error("cannot write '" + path + "': invalid time base " + std::to_string(opt.time_base.num) + "/" +
                    std::to_string(opt.time_base.den));
    if (opt.crf < 0 || opt.crf > 51)
        throw Error("cannot write '" + path + "': CRF " + std::to_string(opt.crf) + " is outside 0..51");
}

// The video stream and its encoder: H.264 in the input's chroma format and
// depth when libx264 and the size allow (see media.hpp).
void VideoWriter::Impl::open_video_stream(const AVCodec* codec) {
    vst = avformat_new_stream(oc, nullptr);
    if (!vst) fail("cannot write", path, AVERROR(ENOMEM), "avformat_new_stream");

    const AVRational tb{opt.time_base.num, opt.time_base.den};
    const AVRational fr{opt.frame_rate.num, opt.frame_rate.den};
    AVRational sar{opt.sample_aspect_ratio.num, opt.sample_aspect_ratio.den};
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
    int ret = open_encoder(codec, by_chroma[deep][chroma]);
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
    if (valid(fr)) default_duration = av_rescale_q(1, av_inv_q(fr), tb);
}

// The encoder's input frame, and the conversion into it when the caller's
// frames are packed (RGB -> YUV) or planar in another format (YUV -> YUV).
void VideoWriter::Impl::prepare_frames() {
    const bool planar = is_planar(opt.format);
    const int matrix = matrix_or_guess(opt.color_space, opt.height);
    const bool full = opt.color_range == AVCOL_RANGE_JPEG;
    frame = av_frame_alloc();
    pkt = av_packet_alloc();
    if (!frame || !pkt) fail("cannot write", path, AVERROR(ENOMEM), "av_frame_alloc");
    frame->format = enc->pix_fmt;
    frame->width = enc->width;
    frame->height = enc->height;
    int ret = av_frame_get_buffer(frame, 0);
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
}

// Opens the file and writes the header.
void VideoWriter::Impl::open_file() {
    const AVRational tb{opt.time_base.num, opt.time_base.den};
    int ret = 0;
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
