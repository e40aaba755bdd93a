// aeroeval videostab — the OpenCV videostab baseline: TwoPassStabilizer with
// KeypointBasedMotionEstimator (GFTT + pyramidal LK + RANSAC) and
// GaussianMotionFilter, frames read and written through aerostab_media.
#include "args.hpp"
#include "commands.hpp"
#include "video_io.hpp"

#include "aerostab_common/atomic_file.hpp"

#include <opencv2/features2d.hpp>
#include <opencv2/videostab.hpp>

#include <chrono>
#include <cstdio>
#include <memory>

namespace aeroeval::cli {

const char* const kVideostabUsage =
    "usage: aeroeval videostab IN OUT [options]\n"
    "\n"
    "Stabilizes IN with OpenCV's videostab module (Debian libopencv-videostab406)\n"
    "and writes OUT (H.264, libx264): TwoPassStabilizer, KeypointBasedMotionEstimator\n"
    "(GFTT corners + pyramidal LK + RANSAC, MotionEstimatorRansacL2), GaussianMotionFilter.\n"
    "Debian's build lacks CLP (no L1 stabilizer) and CUDA (no motion inpainting): the\n"
    "borders are filled as --border says. Frame count and size are kept.\n"
    "\n"
    "options:\n"
    "  --radius N           motion filter radius, frames (default 15; Gaussian sigma = sqrt(radius),\n"
    "                       OpenCV's default)\n"
    "  --model M            translation|translation_and_scale|rotation|rigid|similarity|affine|homography\n"
    "                       (default affine, as OpenCV's videostab sample)\n"
    "  --trim R             trim ratio 0..0.5 (default 0: no crop, borders visible)\n"
    "  --border B           replicate|reflect|constant (default replicate, OpenCV's default)\n"
    "  --crf N              libx264 CRF (default 18)\n"
    "  --preset P           libx264 preset (default medium)\n"
    "  --quiet              print nothing on success\n";

namespace {

class MediaFrameSource : public cv::videostab::IFrameSource {
public:
    explicit MediaFrameSource(std::string path) : path_(std::move(path)) { reset(); }
    void reset() override {
        src_ = std::make_unique<VideoSource>(path_);
        ++passes_;
    }
    cv::Mat nextFrame() override {
        cv::Mat f;
        if (!src_->next(f)) return cv::Mat();
        return f;
    }
    const VideoSource& source() const { return *src_; }

private:
    std::string path_;
    std::unique_ptr<VideoSource> src_;
    int passes_ = 0;
};

cv::videostab::MotionModel parseModel(const std::string& s) {
    using namespace cv::videostab;
    if (s == "translation") return MM_TRANSLATION;
    if (s == "translation_and_scale") return MM_TRANSLATION_AND_SCALE;
    if (s == "rotation") return MM_ROTATION;
    if (s == "rigid") return MM_RIGID;
    if (s == "similarity") return MM_SIMILARITY;
    if (s == "affine") return MM_AFFINE;
    if (s == "homography") return MM_HOMOGRAPHY;
    throw UsageError("--model: unknown motion model '" + s + "'");
}

}  // namespace

int runVideostab(const std::vector<std::string>& argv) {
    const Args a(argv, {"--radius", "--model", "--trim", "--border", "--crf", "--preset"}, {"--quiet"});
    if (a.positional().size() != 2) throw UsageError("expected IN and OUT");
    const std::string in = a.positional()[0], out = a.positional()[1];
    const int radius = a.integer("--radius", 15);
    if (radius < 1 || radius > 1000) throw UsageError("--radius must be 1..1000");
    const double trim = a.num("--trim", 0.0);
    if (trim < 0 || trim > 0.5) throw UsageError("--trim must be 0..0.5");
    const std::string border = a.str("--border", "replicate");
    int border_mode = cv::BORDER_REPLICATE;
    if (border == "reflect") border_mode = cv::BORDER_REFLECT;
    else if (border == "constant") border_mode = cv::BORDER_CONSTANT;
    else if (border != "replicate") throw UsageError("--border must be replicate, reflect or constant");
    const int crf = a.integer("--crf", 18);
    if (crf < 0 || crf > 51) throw UsageError("--crf must be 0..51");
    if (media::output_format_for(out).empty())
        throw UsageError("cannot tell the container from the output name '" + out + "' (use .mp4, .mkv, .mov)");
    const auto model = parseModel(a.str("--model", "affine"));

    const auto t0 = std::chrono::steady_clock::now();
    auto source = cv::makePtr<MediaFrameSource>(in);
    const media::VideoInfo info = source->source().info();
    const double fps = source->source().fps();

    using namespace cv::videostab;
    auto ransac = cv::makePtr<MotionEstimatorRansacL2>(model);
    auto kb = cv::makePtr<KeypointBasedMotionEstimator>(ransac);
    auto stab = cv::makePtr<TwoPassStabilizer>();
    stab->setLog(cv::makePtr<NullLog>());
    stab->setFrameSource(source);
    stab->setMotionEstimator(kb);
    stab->setMotionStabilizer(cv::makePtr<GaussianMotionFilter>(radius));
    stab->setRadius(radius);
    stab->setTrimRatio(float(trim));
    stab->setCorrectionForInclusion(false);
    stab->setBorderMode(border_mode);
    stab->setEstimateTrimRatio(false);

    media::WriterOptions wo = clipWriterOptions(cv::Size(info.width, info.height), fps, crf);
    wo.preset = a.str("--preset", "medium");
    aerostab_common::PendingFile part(out);  // beside OUT, removed unless complete
    int frames = 0;
    try {
        media::VideoWriter writer(part.temp(), wo);
        cv::Mat f;
        while (!(f = stab->nextFrame()).empty()) {
            if (f.type() != CV_8UC3 || f.cols != info.width || f.rows != info.height)
                throw InputError("OpenCV videostab returned a frame of another size or type");
            cv::Mat c = f.isContinuous() ? f : f.clone();
            writer.write(c.data, int(c.step), frames++);
        }
        writer.finish();
    } catch (const cv::Exception& e) {
        throw InputError(std::string("OpenCV videostab failed: ") + e.what());
    }
    if (frames == 0) throw InputError("no frame could be decoded from '" + in + "'");
    std::string why;
    if (!part.commit(why)) throw InputError("cannot rename '" + part.temp() + "' to '" + out + "'");
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!a.flag("--quiet"))
        std::printf("aeroeval videostab: wrote %s (%d frames, %dx%d) in %.1f s (%.1f frames/s incl. decode and "
                    "encode)\n",
                    out.c_str(), frames, info.width, info.height, secs, frames / secs);
    return 0;
}

}  // namespace aeroeval::cli
