#include "libav_util.hpp"

#include <cstdio>

namespace media {
namespace {

// Matrix assumed for a stream that does not say: what most players do
// (BT.709 for HD, BT.601 for SD). swscale alone would always assume BT.601.
int guess_matrix(int height) { return height >= 720 ? AVCOL_SPC_BT709 : AVCOL_SPC_SMPTE170M; }

}  // namespace

std::string av_error_text(int err) {
    char buf[AV_ERROR_MAX_STRING_SIZE] = {0};
    if (av_strerror(err, buf, sizeof buf) < 0)
        std::snprintf(buf, sizeof buf, "error %d", err);
    return buf;
}

void fail(const std::string& what, const std::string& file, int err, const char* call) {
    throw Error(what + " '" + file + "': " + av_error_text(err) + " (" + call + ")", err);
}

void fail_msg(const std::string& what, const std::string& file, const std::string& text, const char* call) {
    throw Error(what + " '" + file + "': " + text + " (" + call + ")");
}

AVPixelFormat to_av(PixelFormat f) {
    switch (f) {
    case PixelFormat::BGR24: return AV_PIX_FMT_BGR24;
    case PixelFormat::RGBA32: return AV_PIX_FMT_RGBA;
    case PixelFormat::GRAY8: return AV_PIX_FMT_GRAY8;
    case PixelFormat::YUV420P: return AV_PIX_FMT_YUV420P;
    case PixelFormat::YUV422P: return AV_PIX_FMT_YUV422P;
    case PixelFormat::YUV444P: return AV_PIX_FMT_YUV444P;
    case PixelFormat::YUV420P10: return AV_PIX_FMT_YUV420P10LE;
    case PixelFormat::YUV422P10: return AV_PIX_FMT_YUV422P10LE;
    case PixelFormat::YUV444P10: return AV_PIX_FMT_YUV444P10LE;
    }
    return AV_PIX_FMT_NONE;
}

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

int bytes_per_pixel(PixelFormat f) {
    switch (f) {
    case PixelFormat::BGR24: return 3;
    case PixelFormat::GRAY8: return 1;
    default: return 4;
    }
}

bool is_jpeg_format(AVPixelFormat f) {
    return f == AV_PIX_FMT_YUVJ420P || f == AV_PIX_FMT_YUVJ422P || f == AV_PIX_FMT_YUVJ444P ||
           f == AV_PIX_FMT_YUVJ440P || f == AV_PIX_FMT_YUVJ411P;
}

int matrix_or_guess(int colorspace, int height) {
    if (colorspace == AVCOL_SPC_UNSPECIFIED || colorspace == AVCOL_SPC_RGB ||
        colorspace == AVCOL_SPC_RESERVED || colorspace < 0 || colorspace >= AVCOL_SPC_NB)
        return guess_matrix(height);
    return colorspace;
}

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

bool planar_layout(PixelFormat f, PlanarLayout& out) {
    out = PlanarLayout{};
    switch (f) {
    case PixelFormat::BGR24:
    case PixelFormat::RGBA32:
    case PixelFormat::GRAY8: return false;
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

}  // namespace media
