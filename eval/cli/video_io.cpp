#include "video_io.hpp"

#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <fstream>
#include <sys/stat.h>

namespace aeroeval::cli {
namespace {

void requireFile(const std::string& path, const char* what) {
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0) throw InputError(std::string(what) + " '" + path + "' does not exist");
    if (!S_ISREG(st.st_mode)) throw InputError(std::string(what) + " '" + path + "' is not a regular file");
    std::ifstream f(path, std::ios::binary);
    if (!f) throw InputError(std::string(what) + " '" + path + "' cannot be opened for reading");
}

}  // namespace

VideoSource::VideoSource(const std::string& path, media::PixelFormat format) : path_(path) {
    requireFile(path, "video");
    try {
        reader_ = std::make_unique<media::VideoReader>(path, format);
    } catch (const media::Error& e) {
        throw InputError("cannot read video '" + path + "': " + e.what());
    }
    if (reader_->info().still_image)
        throw InputError("'" + path + "' is a single still image, not a video");
}

double VideoSource::fps() const {
    const double f = reader_->info().frame_rate.value();
    return f > 0.0 && f < 1000.0 ? f : 30.0;
}

bool VideoSource::next(cv::Mat& bgr) {
    try {
        if (!reader_->read(frame_)) return false;
    } catch (const media::Error& e) {
        throw InputError("cannot decode video '" + path_ + "': " + e.what());
    }
    const int type = frame_.format == media::PixelFormat::GRAY8 ? CV_8UC1 : CV_8UC3;
    cv::Mat view(frame_.height, frame_.width, type, frame_.data.data(), size_t(frame_.stride));
    bgr = view.clone();
    ++decoded_;
    return true;
}

cv::Mat readStill(const std::string& path) {
    requireFile(path, "still image");
    cv::Mat img = cv::imread(path, cv::IMREAD_COLOR);
    if (img.empty()) throw InputError("cannot decode still image '" + path + "' (not an image OpenCV can read)");
    return img;
}

media::Rational rationalFps(double fps) {
    const double r = std::round(fps);
    if (std::abs(fps - r) < 1e-6) return {int(r), 1};
    const double ntsc = std::round(fps * 1.001);
    if (std::abs(fps - ntsc * 1000.0 / 1001.0) < 1e-3) return {int(ntsc * 1000), 1001};
    return {int(std::lround(fps * 1000.0)), 1000};
}

media::WriterOptions clipWriterOptions(cv::Size size, double fps, int crf) {
    media::WriterOptions wo;
    wo.width = size.width;
    wo.height = size.height;
    wo.format = media::PixelFormat::BGR24;
    wo.frame_rate = rationalFps(fps);
    wo.time_base = media::Rational{wo.frame_rate.den, wo.frame_rate.num};
    wo.crf = crf;
    return wo;
}

}  // namespace aeroeval::cli
