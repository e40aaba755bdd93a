// core_bench — micro-benchmarks of the per-frame stages of aerostab's two
// passes, on a real aerial frame (samples/aero1.jpg, the centre 16:9 crop
// scaled to 1280x720 and 1920x1080) and a "next" frame: the same picture
// rotated 0.3 degrees and shifted (3.2, -1.7) px, as consecutive frames of a
// shaky clip are. The argument of each benchmark is the source frame height
// (720 or 1080), or the point count for the optical-flow ones.
//
//   build/bench/core_bench [--benchmark_filter=REGEX] [--benchmark_min_time=SECONDS]
//   AEROSTAB_BENCH_IMAGE=other.jpg build/bench/core_bench
//
// Stages, in the order of a frame's way through pass 1 and pass 2:
//   GreyResize       BGR -> grey + INTER_AREA resize to the analysis width (480), as Analyzer::push
//   YResize          the same resize of a Y plane alone (no colour conversion: a YUV input path)
//   SiftDetect       aerostab's SIFT detector (make_feature_detector("sift"), defaults) at the analysis size
//   MatchRatio       core matcher, full ratio test (1000 x 1000 keypoints)
//   MatchGuided      core matcher, guided (radius 0.1 x 480 around the motion's prediction)
//   RansacSimilarity core RANSAC similarity (chi-square threshold, adaptive iterations) on those matches
//   MovingObjects    MovingObjectDetector::process per frame, over a 24-frame pan of the still (no movers)
//   WarpBGR          pass 2's warp of a full BGR frame (core BlackBorder, bilinear)
//   WarpYUV420       the same warp per plane of a YUV 4:2:0 frame (Y full size, U and V half size)
//   NeighbourFillYUV420  border=fill of one YUV 4:2:0 frame at zoom 1 (NeighbourFill::render, window 10,
//                    21 frames of a shaky hover of about 1% of the width, held at the middle frame's view)
//   BuildPyramid, GoodFeatures, OpticalFlowLK/N   OpenCV pyramidal LK at the analysis size (N tracked points)
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "aerostab/border_filler.hpp"
#include "aerostab/planar.hpp"
#include "aerostab/feature_detector.hpp"
#include "aerostab/matcher.hpp"
#include "aerostab/motion_model.hpp"
#include "aerostab/moving_objects.hpp"
#include "aerostab/neighbour_fill.hpp"
#include "aerostab/ransac.hpp"
#include "aerostab/similarity.hpp"

namespace {

using namespace aerostab;

constexpr int kAnalysisWidth = 480;  // AnalysisParams::analysis_width
constexpr double kAngleDeg = 0.3;
const cv::Point2d kShift(3.2, -1.7);

std::string image_path() {
    const char* env = std::getenv("AEROSTAB_BENCH_IMAGE");
    return env && *env ? env : AEROSTAB_SAMPLES_DIR "/aero1.jpg";
}

// The still's centre 16:9 crop, once.
const cv::Mat& still() {
    static const cv::Mat s = [] {
        cv::Mat img = cv::imread(image_path(), cv::IMREAD_COLOR);
        if (img.empty()) throw std::runtime_error("core_bench: cannot read " + image_path());
        const int h = std::min(img.rows, img.cols * 9 / 16);
        const int w = h * 16 / 9;
        return img(cv::Rect((img.cols - w) / 2, (img.rows - h) / 2, w, h)).clone();
    }();
    return s;
}

// The frame moved as the camera would between two frames: rotation about the
// centre and a shift (in this frame's pixels, scaled with its width).
cv::Mat moved(const cv::Mat& f, double angle_deg, cv::Point2d shift) {
    cv::Mat m = cv::getRotationMatrix2D(cv::Point2f((f.cols - 1) * 0.5f, (f.rows - 1) * 0.5f), angle_deg, 1.0);
    m.at<double>(0, 2) += shift.x;
    m.at<double>(1, 2) += shift.y;
    cv::Mat out;
    cv::warpAffine(f, out, m, f.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
    return out;
}

cv::Size analysis_size(cv::Size frame) {
    return {kAnalysisWidth, static_cast<int>(std::lround(double(frame.height) * kAnalysisWidth / frame.width))};
}

// Everything a benchmark of one source size needs, computed once per size.
struct Pair {
    cv::Mat bgr, bgr_next;        // full size
    cv::Mat gray, gray_next;      // analysis size, as Analyzer::push makes them
    Features f, f_next;           // SIFT at the analysis size
    Correspondences matches;      // ratio test, f -> f_next
};

const Pair& pair_of(int height) {
    static std::map<int, std::unique_ptr<Pair>> cache;
    auto& slot = cache[height];
    if (!slot) {
        auto p = std::make_unique<Pair>();
        const cv::Size size(height * 16 / 9, height);
        cv::resize(still(), p->bgr, size, 0, 0, cv::INTER_CUBIC);
        const double k = size.width / 1280.0;
        p->bgr_next = moved(p->bgr, kAngleDeg, kShift * k);
        for (auto [in, out] : {std::pair{&p->bgr, &p->gray}, std::pair{&p->bgr_next, &p->gray_next}}) {
            cv::Mat g;
            cv::cvtColor(*in, g, cv::COLOR_BGR2GRAY);
            cv::resize(g, *out, analysis_size(size), 0, 0, cv::INTER_AREA);
        }
        auto det = make_feature_detector("sift", DetectorParams{});
        p->f = det->detect(p->gray);
        p->f_next = det->detect(p->gray_next);
        p->matches = match_ratio(p->f, p->f_next, 0.8);
        slot = std::move(p);
    }
    return *slot;
}

// Centred coordinates, as the Analyzer hands them to RANSAC.
void centred(const Pair& p, std::vector<cv::Point2d>& src, std::vector<cv::Point2d>& dst) {
    const cv::Point2d c((p.gray.cols - 1) * 0.5, (p.gray.rows - 1) * 0.5);
    src.clear();
    dst.clear();
    for (size_t i = 0; i < p.matches.prev.size(); ++i) {
        src.push_back(p.matches.prev[i] - c);
        dst.push_back(p.matches.cur[i] - c);
    }
}

void per_frame(benchmark::State& st) {
    st.SetItemsProcessed(st.iterations());  // items/s = frames/s
}

void BM_GreyResize(benchmark::State& st) {
    const Pair& p = pair_of(int(st.range(0)));
    cv::Mat g, small;
    for (auto _ : st) {
        cv::cvtColor(p.bgr, g, cv::COLOR_BGR2GRAY);
        cv::resize(g, small, p.gray.size(), 0, 0, cv::INTER_AREA);
        benchmark::DoNotOptimize(small.data);
    }
    per_frame(st);
}

void BM_YResize(benchmark::State& st) {
    const Pair& p = pair_of(int(st.range(0)));
    cv::Mat y;
    cv::cvtColor(p.bgr, y, cv::COLOR_BGR2GRAY);  // stands in for the decoder's Y plane
    cv::Mat small;
    for (auto _ : st) {
        cv::resize(y, small, p.gray.size(), 0, 0, cv::INTER_AREA);
        benchmark::DoNotOptimize(small.data);
    }
    per_frame(st);
}

void BM_SiftDetect(benchmark::State& st) {
    const Pair& p = pair_of(int(st.range(0)));
    auto det = make_feature_detector("sift", DetectorParams{});
    size_t n = 0;
    for (auto _ : st) {
        Features f = det->detect(p.gray_next);
        n = f.keypoints.size();
        benchmark::DoNotOptimize(f.descriptors.data);
    }
    st.counters["keypoints"] = double(n);
    per_frame(st);
}

void BM_MatchRatio(benchmark::State& st) {
    const Pair& p = pair_of(int(st.range(0)));
    size_t n = 0;
    for (auto _ : st) {
        Correspondences c = match_ratio(p.f, p.f_next, 0.8);
        n = c.prev.size();
        benchmark::DoNotOptimize(c.prev.data());
    }
    st.counters["matches"] = double(n);
    per_frame(st);
}

void BM_MatchGuided(benchmark::State& st) {
    const Pair& p = pair_of(int(st.range(0)));
    // The Analyzer predicts with the last motion; here, the true one (which
    // the last motion of a steady camera approximates).
    const double k = p.gray.cols / double(p.bgr.cols);
    const Similarity truth = Similarity::from_params(1.0, -kAngleDeg * CV_PI / 180.0, kShift.x * p.bgr.cols / 1280.0 * k,
                                                     kShift.y * p.bgr.cols / 1280.0 * k);
    const Similarity back = truth.inverse();
    const cv::Point2d c((p.gray.cols - 1) * 0.5, (p.gray.rows - 1) * 0.5);
    size_t n = 0;
    for (auto _ : st) {
        Correspondences m = match_guided(p.f, p.f_next, 0.8, 0.1 * p.gray.cols, [&](const cv::Point2f& q) {
            const cv::Point2d r = back.apply(cv::Point2d(q.x, q.y) - c) + c;
            return cv::Point2f(float(r.x), float(r.y));
        });
        n = m.prev.size();
        benchmark::DoNotOptimize(m.prev.data());
    }
    st.counters["matches"] = double(n);
    per_frame(st);
}

void BM_RansacSimilarity(benchmark::State& st) {
    const Pair& p = pair_of(int(st.range(0)));
    std::vector<cv::Point2d> src, dst;
    centred(p, src, dst);
    auto model = make_motion_model("similarity");
    RansacParams rp;
    RansacResult r;
    for (auto _ : st) {
        r = ransac_fit(*model, src, dst, rp);
        benchmark::DoNotOptimize(r.model.a);
    }
    st.counters["matches"] = double(src.size());
    st.counters["inliers"] = double(r.inlier_count);
    st.counters["iterations"] = double(r.iterations);
    per_frame(st);
}

// The moving-object detector's per-frame work (residual chains, thresholds,
// clustering, frame-difference search and scan, tracker) over a short pan of
// the still: kFrames frames at the analysis size, features, matches and
// motion precomputed.
void BM_MovingObjects(benchmark::State& st) {
    constexpr int kFrames = 24;
    const Pair& p = pair_of(int(st.range(0)));
    struct Frame {
        Features f;
        cv::Mat gray;
        Correspondences m;
        cv::Matx33d reg;
        std::vector<uint8_t> inliers;
        bool ok = false;
    };
    static std::map<int, std::vector<Frame>> seqs;
    std::vector<Frame>& seq = seqs[int(st.range(0))];
    const cv::Size as = p.gray.size();
    MovingObjectParams mp;
    if (seq.empty()) {
        auto det = make_feature_detector("sift", DetectorParams{});
        auto model = make_motion_model("similarity");
        MovingObjectDetector helper(mp, as);  // only for pixel()
        const cv::Point2d c((as.width - 1) * 0.5, (as.height - 1) * 0.5);
        for (int i = 0; i < kFrames; ++i) {
            Frame fr;
            // 1.5 px/frame pan plus a small wobble, in full-frame pixels.
            const cv::Point2d shift(1.5 * i, 0.8 * std::sin(i * 0.9));
            cv::Mat full = moved(p.bgr, 0.05 * std::sin(i * 0.7), shift), g;
            cv::cvtColor(full, g, cv::COLOR_BGR2GRAY);
            cv::resize(g, fr.gray, as, 0, 0, cv::INTER_AREA);
            fr.f = det->detect(fr.gray);
            if (i > 0) {
                fr.m = match_ratio(seq.back().f, fr.f, 0.8);
                std::vector<cv::Point2d> src, dst;
                for (size_t j = 0; j < fr.m.prev.size(); ++j) {
                    src.push_back(fr.m.prev[j] - c);
                    dst.push_back(fr.m.cur[j] - c);
                }
                RansacResult r = ransac_fit(*model, src, dst, RansacParams{});
                fr.ok = r.ok;
                fr.reg = helper.pixel(r.model);
                fr.inliers = r.inliers;
            } else {
                fr.reg = cv::Matx33d::eye();
            }
            seq.push_back(std::move(fr));
        }
    }
    // One iteration = one frame; after the last frame the sequence starts
    // again as after a failed estimate (chains and history restart), as the
    // Analyzer does for a first frame.
    MovingObjectDetector d(mp, as);
    int64_t index = 0;
    size_t candidates = 0;
    for (auto _ : st) {
        const int i = int(index % kFrames);
        const Frame& fr = seq[i];
        FrameDetections out = i == 0 ? d.process(index, {}, fr.f, fr.gray, cv::Matx33d::eye(), false, {})
                                     : d.process(index, fr.m, fr.f, fr.gray, fr.reg, fr.ok, fr.inliers);
        for (auto c : out.candidate) candidates += c;
        benchmark::DoNotOptimize(out.candidate.data());
        ++index;
    }
    st.counters["candidates_per_frame"] = double(candidates) / double(index);
    per_frame(st);
}

// Pass 2's correction: a small rotation and zoom (the crop) about the centre.
cv::Matx23d correction(cv::Size s) {
    return Similarity::from_params(1.02, 0.004, 2.5, -1.25).to_pixel_affine(s.width, s.height);
}

void BM_WarpBGR(benchmark::State& st) {
    const Pair& p = pair_of(int(st.range(0)));
    auto filler = make_border_filler("black");
    const cv::Matx23d m = correction(p.bgr.size());
    cv::Mat out;
    for (auto _ : st) {
        filler->warp(p.bgr, out, m, cv::INTER_LINEAR, BorderFiller::packed_black(3));
        benchmark::DoNotOptimize(out.data);
    }
    per_frame(st);
}

void BM_WarpYUV420(benchmark::State& st) {
    const Pair& p = pair_of(int(st.range(0)));
    cv::Mat yuv;  // I420: Y (h rows) then U and V (h/4 rows each of the same width)
    cv::cvtColor(p.bgr, yuv, cv::COLOR_BGR2YUV_I420);
    const int w = p.bgr.cols, h = p.bgr.rows;
    const cv::Mat y = yuv.rowRange(0, h);
    const cv::Mat u = yuv.rowRange(h, h + h / 4).reshape(1, h / 2);
    const cv::Mat v = yuv.rowRange(h + h / 4, h + h / 2).reshape(1, h / 2);
    auto filler = make_border_filler("black");
    const cv::Matx23d my = correction({w, h});
    // The plugin's own plane geometry (4:2:0, left-sited chroma, limited range).
    const auto planes = yuv_planes(1, 1, ChromaSiting::Left, false, 8);
    const cv::Matx23d mc = plane_affine(my, planes[1]);
    cv::Mat oy, ou, ov;
    for (auto _ : st) {
        filler->warp(y, oy, my, cv::INTER_LINEAR, planes[0].black);
        filler->warp(u, ou, mc, cv::INTER_LINEAR, planes[1].black);
        filler->warp(v, ov, mc, cv::INTER_LINEAR, planes[2].black);
        benchmark::DoNotOptimize(oy.data);
        benchmark::DoNotOptimize(ov.data);
    }
    per_frame(st);
}

// border=fill: 21 frames of the still along a shaky path (translations of
// about 1% of the width, rotations of 0.01 rad), output held at frame 10's
// view, so every frame but 10 leaves a border its neighbours fill.
void BM_NeighbourFillYUV420(benchmark::State& st) {
    const Pair& p = pair_of(int(st.range(0)));
    const int w = p.bgr.cols, h = p.bgr.rows, n = 21, k = 10;
    const double amp = 0.01 * w;
    std::vector<FillFrame> frames(n);
    std::vector<std::vector<cv::Mat>> planes(n);
    for (int j = 0; j < n; ++j) {
        const double t = j;
        frames[j].view = Similarity::from_params(1.0, 0.01 * std::sin(0.9 * t), amp * std::sin(0.7 * t),
                                                 amp * std::cos(0.55 * t));
        cv::Mat f, yuv;
        cv::warpAffine(p.bgr, f, frames[j].view.to_pixel_affine(w, h), p.bgr.size(), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                       cv::BORDER_REFLECT);
        cv::cvtColor(f, yuv, cv::COLOR_BGR2YUV_I420);
        planes[j] = {yuv.rowRange(0, h).clone(), yuv.rowRange(h, h + h / 4).reshape(1, h / 2).clone(),
                     yuv.rowRange(h + h / 4, h + h / 2).reshape(1, h / 2).clone()};
    }
    for (int j = 0; j < n; ++j) frames[j].correction = frames[k].view.inverse().after(frames[j].view);
    const auto geo = yuv_planes(1, 1, ChromaSiting::Left, false, 8);
    NeighbourFill fill(FillParams{}, frames, w, h, {geo.begin(), geo.end()}, cv::INTER_LINEAR, true);
    for (int j = 0; j < n; ++j) fill.push(planes[j], j);
    std::vector<cv::Mat> out;
    cv::Mat mask;
    int64_t target = 0;
    for (auto _ : st) {
        fill.render(target, out, &mask);  // every frame of the ring in turn
        target = (target + 1) % n;
        benchmark::DoNotOptimize(out[0].data);
    }
    per_frame(st);
}

// Optical flow at the analysis size of the 1080p pair (the cheaper analysis
// being designed: track corners instead of matching SIFT descriptors).
constexpr int kLkHeight = 1080;
const cv::Size kLkWin(21, 21);
constexpr int kLkLevels = 3;

std::vector<cv::Point2f> corners(const cv::Mat& gray, int n) {
    std::vector<cv::Point2f> c;
    cv::goodFeaturesToTrack(gray, c, n, 0.01, 5.0);
    return c;
}

void BM_BuildPyramid(benchmark::State& st) {
    const Pair& p = pair_of(kLkHeight);
    std::vector<cv::Mat> pyr;
    for (auto _ : st) {
        cv::buildOpticalFlowPyramid(p.gray_next, pyr, kLkWin, kLkLevels);
        benchmark::DoNotOptimize(pyr.data());
    }
    per_frame(st);
}

void BM_GoodFeatures(benchmark::State& st) {
    const Pair& p = pair_of(kLkHeight);
    size_t n = 0;
    for (auto _ : st) {
        std::vector<cv::Point2f> c = corners(p.gray, int(st.range(0)));
        n = c.size();
        benchmark::DoNotOptimize(c.data());
    }
    st.counters["corners"] = double(n);
    per_frame(st);
}

// calcOpticalFlowPyrLK of N corners from the frame to the next, on the
// images (it builds both pyramids inside) and on prebuilt pyramids (the
// previous frame's pyramid is kept from the frame before in a real loop).
void BM_OpticalFlowLK(benchmark::State& st) {
    const Pair& p = pair_of(kLkHeight);
    const std::vector<cv::Point2f> pts = corners(p.gray, int(st.range(0)));
    const bool pyramids = st.range(1) != 0;
    std::vector<cv::Mat> pa, pb;
    cv::buildOpticalFlowPyramid(p.gray, pa, kLkWin, kLkLevels);
    cv::buildOpticalFlowPyramid(p.gray_next, pb, kLkWin, kLkLevels);
    std::vector<cv::Point2f> next;
    std::vector<uint8_t> status;
    std::vector<float> err;
    for (auto _ : st) {
        if (pyramids)
            cv::calcOpticalFlowPyrLK(pa, pb, pts, next, status, err, kLkWin, kLkLevels);
        else
            cv::calcOpticalFlowPyrLK(p.gray, p.gray_next, pts, next, status, err, kLkWin, kLkLevels);
        benchmark::DoNotOptimize(next.data());
    }
    size_t ok = 0;
    for (auto s : status) ok += s;
    st.counters["points"] = double(pts.size());
    st.counters["tracked"] = double(ok);
    per_frame(st);
}

// Sizes: 720 and 1080 (source frame height).
void sizes(benchmark::internal::Benchmark* b) { b->Arg(720)->Arg(1080)->Unit(benchmark::kMillisecond); }

BENCHMARK(BM_GreyResize)->Apply(sizes);
BENCHMARK(BM_YResize)->Apply(sizes);
BENCHMARK(BM_SiftDetect)->Apply(sizes);
BENCHMARK(BM_MatchRatio)->Apply(sizes);
BENCHMARK(BM_MatchGuided)->Apply(sizes);
BENCHMARK(BM_RansacSimilarity)->Apply(sizes);
BENCHMARK(BM_MovingObjects)->Apply(sizes);
BENCHMARK(BM_WarpBGR)->Apply(sizes);
BENCHMARK(BM_WarpYUV420)->Apply(sizes);
BENCHMARK(BM_NeighbourFillYUV420)->Apply(sizes);
BENCHMARK(BM_BuildPyramid)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_GoodFeatures)->Arg(300)->Arg(600)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_OpticalFlowLK)->ArgNames({"points", "pyramids"})->ArgsProduct({{300, 600}, {0, 1}})->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
