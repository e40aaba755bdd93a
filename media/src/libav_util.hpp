// libav_util.hpp — inside the media library only: what the reader and the
// writer share on the libav* side (error messages, the pixel formats in
// FFmpeg's terms, the colour matrix guess, the swscale flags).
//
// FFmpeg 5.1 (libavformat 59 / libavcodec 59 / libswscale 6 / libavutil 57).
// Structure follows FFmpeg's doc/examples (demux_decode.c, encode_video.c,
// remux.c, transcode.c): one send/receive loop for decoding, one for
// encoding, packet timestamps rescaled with av_packet_rescale_ts after the
// header is written, every return code checked and turned into a media::Error
// whose text names the file, the problem (av_strerror) and the libav call.
#pragma once

#include "aerostab_media/media.hpp"

#include <chrono>
#include <string>

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/avutil.h>
#include <libavutil/pixdesc.h>
#include <libswscale/swscale.h>
}

namespace media {

std::string av_error_text(int err);

// "WHAT 'FILE': TEXT (CALL)"
[[noreturn]] void fail(const std::string& what, const std::string& file, int err, const char* call);
[[noreturn]] void fail_msg(const std::string& what, const std::string& file, const std::string& text, const char* call);

AVPixelFormat to_av(PixelFormat f);
// The planar PixelFormat of an FFmpeg format (yuvj* included), if there is one.
bool from_av(AVPixelFormat f, PixelFormat& out);

double seconds_since(std::chrono::steady_clock::time_point t0);
// Packed formats only.
int bytes_per_pixel(PixelFormat f);
inline bool valid(AVRational r) { return r.num > 0 && r.den > 0; }
bool is_jpeg_format(AVPixelFormat f);

// AVColorSpace values are what sws_getCoefficients() indexes by (it maps
// unknown values to its default), exactly as libavfilter's vf_scale does.
// Unspecified: what most players assume (BT.709 for HD, BT.601 for SD).
int matrix_or_guess(int colorspace, int height);

// yuvj* are the deprecated "full range" aliases; swscale wants the plain
// format plus srcRange=1 (it warns otherwise).
AVPixelFormat dejpeg(AVPixelFormat f, bool& full_range);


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

}  // namespace media
