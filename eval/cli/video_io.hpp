// video_io.hpp — aeroeval's file I/O: videos through aerostab_media, the
// still through OpenCV's imgcodecs. The aerostab_eval library does none.
#pragma once

#include "aerostab_media/media.hpp"

#include <opencv2/core.hpp>

#include <memory>
#include <string>

namespace aeroeval::cli {

// Any problem reading the inputs (missing file, not a video, undecodable
// still): main() prints the message and exits 1.
struct InputError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

class VideoSource {
public:
    // BGR24, or GRAY8: the luma plane as stored (see media.hpp). Throws InputError.
    explicit VideoSource(const std::string& path, media::PixelFormat format = media::PixelFormat::BGR24);
    const media::VideoInfo& info() const { return reader_->info(); }
    double fps() const;  // frame rate, 30 if the file does not say
    // Next frame as BGR 8-bit, or its luma (CV_8UC1) for GRAY8 (a fresh Mat); false at the end.
    bool next(cv::Mat& bgr);
    // GRAY8: every frame so far was the decoded Y plane as stored (not converted by swscale).
    bool asStored() const { return reader_->as_stored(); }
    int64_t decoded() const { return decoded_; }
    const std::vector<std::string>& warnings() const { return reader_->warnings(); }

private:
    std::string path_;
    std::unique_ptr<media::VideoReader> reader_;
    media::Frame frame_;
    int64_t decoded_ = 0;
};

// BGR 8-bit, throws InputError.
cv::Mat readStill(const std::string& path);

// A frame rate as a rational (30 -> 30/1, 29.97 -> 30000/1001, else /1000).
media::Rational rationalFps(double fps);

// H.264 (libx264) at `crf` from BGR frames, frame k at time k / fps; the
// preset is the caller's.
media::WriterOptions clipWriterOptions(cv::Size size, double fps, int crf);

}  // namespace aeroeval::cli
