// media.hpp — the FFmpeg (libav*) side of aerostab (library aerostab_media):
// decode a video file to packed BGR24/RGBA frames, hand out the decoder's
// own planar YUV frames without a copy, or its luma plane (GRAY8) as
// stored, and encode packed or planar frames to H.264 with the input's
// audio copied untouched. Used by aerohost, aeroeval and the tests; it knows
// nothing of the stabilizer. Every failure throws media::Error with a
// message that names the file and the libav call.
#pragma once

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace media {

struct Error : std::runtime_error {
    explicit Error(const std::string& what, int av_code = 0) : std::runtime_error(what), code(av_code) {}
    int code;  // the failing libav call's AVERROR code (e.g. AVERROR(ENOSPC)), 0 if none
    // The errno value behind `code` (ENOSPC, EFBIG, ...), 0 if it is not a
    // system error (AVERROR(e) is -e; libav's own codes are large tags).
    int system_errno() const { return code < 0 && code > -4096 ? -code : 0; }
};

enum class PixelFormat {
    BGR24,
    RGBA32,
    // Reading only: the luma (Y) plane. 8-bit YUV and gray sources give their
    // decoded Y plane unchanged (limited-range 16..235 for the usual H.264,
    // the samples ffmpeg's psnr filter sees); others (RGB, more than 8 bits)
    // are converted by swscale (bicubic, its default matrix). Each frame
    // comes at its decoded size (no scaling when the stream changes size).
    GRAY8,
    // Planar Y, Cb, Cr; chroma planes of ceil(w/sx) x ceil(h/sy) samples. The
    // 10-bit ones hold 0..1023 in native (little-endian) uint16_t, as FFmpeg's *p10le.
    YUV420P,
    YUV422P,
    YUV444P,
    YUV420P10,
    YUV422P10,
    YUV444P10
};

// Planar formats: chroma subsampling shifts and bytes per sample. False for packed formats.
struct PlanarLayout {
    int shift_x = 0, shift_y = 0;  // chroma is 2^shift_x x 2^shift_y times smaller
    int bytes = 1;                 // per sample: 1 (8-bit) or 2 (10-bit)
};
bool planar_layout(PixelFormat f, PlanarLayout& out);
inline bool is_planar(PixelFormat f) {
    PlanarLayout l;
    return planar_layout(f, l);
}
// FFmpeg's name of the format ("yuv420p10le", "bgr24", ...).
const char* pixel_format_name(PixelFormat f);

struct Rational {
    int num = 0;
    int den = 1;
    double value() const { return den ? double(num) / den : 0.0; }
};

// What a reader learned about the file's video stream.
struct VideoInfo {
    int width = 0;
    int height = 0;
    Rational time_base;        // of the video stream; frame pts are in it
    Rational frame_rate;       // avg_frame_rate (falls back to r_frame_rate)
    int64_t frame_count = -1;  // nb_frames from the container, -1 if unknown
    double duration = 0.0;     // seconds, 0 if unknown
    double start_time = 0.0;   // seconds: the video stream's start time (0 if unknown)
    // Length of the video stream alone as the container states it, seconds (the
    // stream's own duration, or Matroska's per-track DURATION tag); 0 if the
    // container knows only the whole file's (which audio may make longer).
    // Compared with what decodes, it tells a file cut off early.
    double video_duration = 0.0;
    double rotation = 0.0;     // display-matrix rotation in degrees, 0 if none
                               // (av_display_rotation_get: counter-clockwise, as ffprobe prints it)
    bool has_display_matrix = false;
    int32_t display_matrix[9] = {0};
    bool has_audio = false;
    std::string codec_name;
    // Added for aerohost (all optional to use):
    std::string format_name;   // demuxer name, e.g. "mov,mp4,m4a,3gp,3g2,mj2"
    // The file is a single still picture (image2 demuxer with one image, or an
    // image pipe demuxer such as png_pipe): libavformat reads it as a
    // one-frame "video", but it is not a clip to stabilize.
    bool still_image = false;
    Rational sample_aspect_ratio{0, 1};  // 0/1 if unknown (square pixels assumed)
    // Colour description of the stream, as the raw libavutil enum values
    // (AVColorSpace, AVColorRange, AVColorPrimaries, AVColorTransferCharacteristic);
    // 2 / 0 / 2 / 2 mean "unspecified". The reader converts each frame with the
    // matrix and range the frame itself carries.
    int color_space = 2;
    int color_range = 0;
    int color_primaries = 2;
    int color_trc = 2;
    // Where subsampled chroma sits: the raw AVChromaLocation (0 unspecified,
    // 1 left, 2 center, 3 topleft, 4 top, 5 bottomleft, 6 bottom).
    int chroma_location = 0;
    // The stream's own pixel format (e.g. "yuv420p", "yuvj420p", "yuv420p10le").
    std::string pix_fmt_name;
    // That format as one of the planar formats above when it is one (yuvj*
    // are their yuv* twins with color_range full, which is then set); BGR24 when
    // it is none of them (RGB, NV12, 12-bit, gray, ...).
    PixelFormat native_format = PixelFormat::BGR24;
};

// One decoded frame, top row first.
struct Frame {
    int width = 0;
    int height = 0;
    int stride = 0;        // bytes per row
    PixelFormat format = PixelFormat::BGR24;
    std::vector<uint8_t> data;  // packed formats
    // Planar formats: the three planes and their strides in bytes. They point
    // into `owner` (the decoder's own frame when no conversion was needed: no
    // copy), which copies of this Frame share.
    const uint8_t* planes[3] = {nullptr, nullptr, nullptr};
    int plane_stride[3] = {0, 0, 0};
    std::shared_ptr<const void> owner;
    int64_t pts = 0;       // in VideoInfo::time_base (best-effort timestamp)
    int64_t duration = 0;  // in time_base, 0 if unknown
    int64_t index = 0;     // 0-based decode order
};

// Decodes the first (best) video stream of a file (cover art is not a video
// stream). Frames are converted with the matrix and range they are tagged
// with (untagged: BT.709 from 720 lines up, BT.601 below); chroma is repeated,
// not interpolated, so that decode -> VideoWriter gives the chroma back
// almost exactly. Any source format swscale knows is accepted (10-bit,
// 4:2:2, 4:4:4, RGB, gray, ...). Damaged packets are skipped and listed in
// warnings(); at the end of the file the decoder is flushed, so the frames
// it still holds come out. A frame without timestamp gets the previous pts +
// its duration (listed in warnings()).
//
// Planar output: when the stream's native_format is listed in `planar`, every
// frame comes in that format instead of `format`, as the decoder's own planes
// when the decoded frame has that format and the stream's size (the usual
// case: no copy, no conversion), else converted to it.
class VideoReader {
public:
    VideoReader(const std::string& path, PixelFormat format, const std::vector<PixelFormat>& planar = {});
    ~VideoReader();
    VideoReader(const VideoReader&) = delete;
    VideoReader& operator=(const VideoReader&) = delete;

    const VideoInfo& info() const;
    // The format read() gives.
    PixelFormat format() const;
    // Next frame in presentation order; false at the end of the stream.
    bool read(Frame& out);
    // Seconds spent in sws_scale (pixel format conversion) so far.
    double convert_seconds() const;
    // True while every frame so far came as the decoder stored it (planar:
    // its own planes; GRAY8: its Y plane copied unchanged); false once one
    // was converted by swscale (always, for BGR24/RGBA32).
    bool as_stored() const;
    // Non-fatal problems met while decoding (corrupt packets skipped, ...).
    const std::vector<std::string>& warnings() const;

    struct Impl;
private:
    std::unique_ptr<Impl> impl_;
};

struct WriterOptions {
    int width = 0;
    int height = 0;
    // Of the frames passed to write() (packed) or write_planes() (planar);
    // not GRAY8.
    // Planar frames are encoded in their own format when libx264 and the
    // frame size allow (4:2:0 needs even sizes, 4:2:2 an even width: else
    // 4:4:4; 10-bit needs a libx264 with 10-bit support: else 8-bit, with a
    // warning), so the usual case has no conversion at all.
    PixelFormat format = PixelFormat::BGR24;
    Rational time_base{1, 25};  // pts of write() are in this
    Rational frame_rate{25, 1};
    int crf = 18;                  // libx264 CRF
    std::string preset = "medium"; // libx264 preset
    // When non-empty, every audio stream of this file is copied untouched
    // (packets remuxed, timestamps rescaled) into the output.
    std::string copy_audio_from;
    // Display matrix to carry over (rotation metadata), if any.
    bool has_display_matrix = false;
    int32_t display_matrix[9] = {0};
    // Added for aerohost: stream properties to carry over (copy them from
    // VideoInfo). Pixel aspect ratio, 0/1 = unknown.
    Rational sample_aspect_ratio{0, 1};
    // Colour description, raw libavutil enum values as in VideoInfo. The
    // RGB->YUV conversion uses this matrix and range, and the output is tagged
    // with them. "Unspecified" matrix (2) picks what the reader assumes for an
    // untagged stream (BT.709 from 720 lines up, BT.601 below) and tags it
    // explicitly; unspecified range (0) encodes limited ("TV") range.
    int color_space = 2;
    int color_range = 0;
    int color_primaries = 2;
    int color_trc = 2;
    int chroma_location = 0;  // raw AVChromaLocation, as in VideoInfo (tags the output)
};

// Copies what the output must keep of the input's picture: display rotation,
// sample aspect ratio and colour description.
void keep_picture_properties(const VideoInfo& in, WriterOptions& out);

// Encodes H.264 (libx264, yuv420p) into any container libavformat guesses
// from the file name (mp4, mkv, mov...). Write to `path` directly; callers
// that need atomicity write to a temporary name and rename.
//
// Odd width or height: 4:2:0 (and 4:2:2) H.264 can only code even sizes (the
// SPS crop works in 2-pixel units), so the size could not be kept. For such
// sizes the writer encodes yuv444p (H.264 "High 4:4:4 Predictive" profile):
// size and frame count are preserved exactly, at the price of players that
// lack that profile (some hardware decoders, browsers). Even sizes always
// give yuv420p High profile. Packed input gives 8 bits per sample; planar
// input keeps its chroma format and depth (High 4:2:2, High 10, ...).
//
// Audio is interleaved progressively: after each write() the audio packets up
// to that frame's time are copied, so memory does not grow with the clip.
// Rotation (display matrix) survives in mp4/mov; other muxers (e.g. Matroska
// in FFmpeg 5.1) have no place for it and drop it.
// Timestamps: the encoder works in options.time_base and packets are
// rescaled to whatever the muxer picked, so mp4/mov give back the pts written
// (also VFR). Matroska stores milliseconds and no negative times: when the
// copied audio starts before 0 (AAC priming), every stream is shifted by that.
class VideoWriter {
public:
    VideoWriter(const std::string& path, const WriterOptions& options);
    ~VideoWriter();  // does not finish(): an unfinished file is incomplete
    VideoWriter(const VideoWriter&) = delete;
    VideoWriter& operator=(const VideoWriter&) = delete;

    // Frame data in options.format, `stride` bytes per row; pts in options.time_base.
    // pts must increase strictly (throws otherwise). duration (time_base
    // units) is the frame's display time; 0 = one frame at options.frame_rate.
    void write(const uint8_t* data, int stride, int64_t pts, int64_t duration = 0);
    // Planar formats: the planes of the next frame, to be filled by the caller
    // and then sent with write_planes(). They are the encoder's own input
    // frame when no conversion is needed. Valid until the next write_planes()
    // or finish().
    struct Planes {
        uint8_t* data[3];
        int stride[3];
    };
    Planes next_planes();
    void write_planes(int64_t pts, int64_t duration = 0);
    // What the encoder takes (see WriterOptions::format), e.g. "yuv420p10le".
    std::string encoder_format() const;
    // Non-fatal notes (e.g. 10-bit not available, written as 8-bit).
    const std::vector<std::string>& warnings() const;
    // Seconds spent in sws_scale (pixel format conversion) so far.
    double convert_seconds() const;
    // Flushes the encoder, copies the audio, writes the trailer, flushes and
    // closes the file. Any failing write (disk full: ENOSPC; file size limit:
    // EFBIG) throws, with Error::code set; the file is then incomplete.
    void finish();

    struct Impl;
private:
    std::unique_ptr<Impl> impl_;
};

// Container libavformat would choose for writing `path` (from its name),
// e.g. "mp4"; empty if the name gives none or that container cannot hold
// H.264. Lets a caller reject an output name before hours of work.
std::string output_format_for(const std::string& path);

// Throws the Error VideoWriter would throw if the audio streams of `from`
// cannot be copied into a file named `to` (e.g. PCM audio into .mp4);
// returns quietly if they can (or there is no audio). Same purpose as above.
void check_audio_copy(const std::string& from, const std::string& to);

// Verbosity of libav*'s own messages on stderr (global to the process).
enum class LogLevel { Quiet, Error, Warning, Info };
void set_log_level(LogLevel level);

}  // namespace media
