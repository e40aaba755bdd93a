#include "pass2.hpp"

#include "abi_frames.hpp"
#include "failure.hpp"
#include "interrupt.hpp"
#include "progress.hpp"
#include "stage_stats.hpp"

#include "aerostab_common/atomic_file.hpp"
#include "aerostab_common/mask_file.hpp"

#include <unistd.h>

#include <cerrno>
#include <deque>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <vector>

namespace aerohost {
namespace {

// "cannot write output 'OUT' (...): WHY (CALL)" for a failed write of the
// temporary file, with a hint when the disk or a size limit is the cause.
std::string write_failure(const media::Error& e, const std::string& out, const std::string& temp) {
    std::string why = e.what();
    const std::string prefix = "cannot write '" + temp + "': ";
    if (why.compare(0, prefix.size(), prefix) == 0) why = why.substr(prefix.size());
    std::string m = "cannot write output '" + out + "' (temporary file '" + temp + "', removed): " + why;
    const int err = e.system_errno();
    if (err == ENOSPC || err == EDQUOT) m += "; the disk is full";
    else if (err == EFBIG) m += "; the file size limit (ulimit -f) or the file system's maximum was reached";
    return m;
}

// The log's frame count (parameter log_frames), or `otherwise` when the
// plugin has none: then it refuses frames past its log itself.
int64_t log_frames(const Instance& inst, int64_t otherwise) {
    char buf[64] = "";
    char* end = nullptr;
    if (inst.api().get_param(inst.get(), "log_frames", buf, sizeof buf) == AEROSTAB_OK) {
        const long long n = std::strtoll(buf, &end, 10);
        if (end != buf && *end == '\0' && n > 0) return n;
    }
    return otherwise;
}

// The input's size, format, time base, audio and picture properties, with -crf and --preset.
media::WriterOptions writer_options(const Options& o, const media::VideoReader& reader) {
    const media::VideoInfo& vi = reader.info();
    media::WriterOptions wo;
    wo.width = vi.width;
    wo.height = vi.height;
    wo.format = reader.format();
    wo.time_base = vi.time_base;  // the input's: pts pass through unchanged
    wo.frame_rate = vi.frame_rate;
    wo.crf = o.crf;
    wo.preset = o.preset;
    if (vi.has_audio) wo.copy_audio_from = o.input;
    media::keep_picture_properties(vi, wo);
    return wo;
}

// One run of pass 2 (see run_pass2); the state the frame loop carries.
class RenderPass {
public:
    RenderPass(const Options& o, const Instance& inst, media::VideoReader& reader, int64_t expected,
               const std::string& log)
        : o_(o), inst_(inst), reader_(reader), vi_(reader.info()), pass1_here_(expected >= 0), expected_(expected),
          log_(log), planar_(media::is_planar(reader.format())) {}

    Decoded run(const std::string& temp, const std::string& out);

private:
    void encode_all(const std::string& temp);
    void render(media::Frame& f);
    aerostab_frame output_frame(const aerostab_frame& like);
    void emit(const aerostab_frame& out);
    void drain();
    void finish();
    [[noreturn]] void count_differs(int64_t got) const;
    void report() const;

    const Options& o_;
    const Instance& inst_;
    media::VideoReader& reader_;
    const media::VideoInfo& vi_;
    const bool pass1_here_;
    int64_t expected_;
    const std::string& log_;
    const bool planar_;
    std::unique_ptr<media::VideoWriter> writer_;
    std::unique_ptr<Progress> progress_;
    std::vector<uint8_t> buf_;  // packed: the rendered BGR24 frame
    Decoded d_;
    StageTimes times_;
    std::string plugin_text_;
    int64_t first_pts_ = 0, last_pts_ = 0, adjusted_ = 0;
    bool writing_ = true;  // tells which side a media::Error came from
    // Queued render (render_push/render_pull, when the plugin has them): the
    // output lags the input; the pts and duration of the frames pushed and not yet out.
    bool queued_ = false;
    std::deque<std::pair<int64_t, int64_t>> pending_;
    int64_t emitted_ = 0;
    aerostab_frame shape_{};  // the stream's frames (geometry, format), for render_pull's output
    // --mask: the validity masks, into a temporary file renamed when pass 2 completes.
    std::unique_ptr<aerostab_common::PendingFile> mask_file_;
    std::unique_ptr<aerostab_common::MaskFileWriter> mask_;
    std::vector<uint8_t> mask_buf_;
};

Decoded RenderPass::run(const std::string& temp, const std::string& out) {
    const aerostab_stream_info si = stream_info(reader_, expected_);
    inst_.check(inst_.api().begin_render(inst_.get(), &si), "begin_render");
    if (!pass1_here_) expected_ = log_frames(inst_, expected_);
    const aerostab_api& api = inst_.api();
    queued_ = AEROSTAB_API_HAS(&api, render_push) && AEROSTAB_API_HAS(&api, render_pull);
    if (!o_.mask.empty()) {
        if (!AEROSTAB_API_HAS(&api, render_mask)) runtime_error("the plugin has no validity masks (render_mask): --mask needs a newer plugin");
        mask_file_.reset(new aerostab_common::PendingFile(o_.mask));
        mask_.reset(new aerostab_common::MaskFileWriter(mask_file_->temp(), vi_.width, vi_.height));
        if (!mask_->ok()) runtime_error("cannot write mask file '" + o_.mask + "'");
        mask_buf_.resize(size_t(vi_.width) * size_t(vi_.height));
    }
    progress_.reset(new Progress(!o_.quiet && isatty(2), 2, expected_));
    try {
        encode_all(temp);
        finish();
    } catch (const media::Error& e) {
        progress_->done(d_.frames);
        if (writing_) runtime_error(write_failure(e, out, temp));
        runtime_error(e.what());
    } catch (const Failure&) {
        progress_->done(d_.frames);
        throw;
    }
    if (mask_) {
        std::string why;
        if (!mask_->close()) runtime_error("cannot write mask file '" + o_.mask + "'");
        if (!mask_file_->commit(why)) runtime_error("cannot write mask file '" + o_.mask + "': " + why);
    }
    report();
    return d_;
}

// Opens the writer and renders every frame the reader gives.
void RenderPass::encode_all(const std::string& temp) {
    writer_.reset(new media::VideoWriter(temp, writer_options(o_, reader_)));
    if (!o_.quiet)
        for (const std::string& w : writer_->warnings()) std::fprintf(stderr, "aerohost: warning: %s\n", w.c_str());
    buf_.resize(planar_ ? 0 : size_t(vi_.width * 3) * size_t(vi_.height));
    media::Frame f;
    for (;;) {
        writing_ = false;
        const auto t0 = StageTimes::Clock::now();
        const bool got = reader_.read(f);
        times_.decode += StageTimes::since(t0);
        if (!got) break;
        writing_ = true;
        check_interrupted();
        render(f);
        progress_->tick(d_.frames);
    }
    writing_ = true;
    drain();
}

// Where the plugin renders a frame: planar, straight into the encoder's input frame; packed, into buf_.
aerostab_frame RenderPass::output_frame(const aerostab_frame& like) {
    aerostab_frame outf = like;
    if (planar_) {
        const media::VideoWriter::Planes p = writer_->next_planes();
        for (int i = 0; i < 3; ++i) {
            outf.planes[i] = p.data[i];
            outf.plane_stride[i] = p.stride[i];
        }
    } else {
        outf.stride = vi_.width * 3;
        outf.data = buf_.data();
    }
    return outf;
}

// One frame: the plugin renders it (or, queued, takes it and may give an earlier one back).
void RenderPass::render(media::Frame& f) {
    const aerostab_api& api = inst_.api();
    const int64_t n = d_.frames;
    if (expected_ >= 0 && n >= expected_) count_differs(n + 1);
    if (n == 0) first_pts_ = f.pts;
    aerostab_frame in = make_frame(f, first_pts_, vi_);
    shape_ = in;
    aerostab_frame outf = output_frame(in);
    pending_.emplace_back(f.pts, f.duration);
    d_.add(f, vi_);
    auto t0 = StageTimes::Clock::now();
    int32_t produced = 1;
    const aerostab_status st =
        queued_ ? api.render_push(inst_.get(), &in, &outf, &produced) : api.render_frame(inst_.get(), &in, &outf);
    times_.plugin += StageTimes::since(t0);
    inst_.check(st, std::string(queued_ ? "render_push" : "render_frame") + " (frame " + std::to_string(n) + ")");
    if (produced) emit(outf);
}

// After the last frame is pushed: the frames the plugin still holds.
void RenderPass::drain() {
    if (!queued_) return;
    for (;;) {
        aerostab_frame outf = output_frame(shape_);
        int32_t produced = 0;
        const auto t0 = StageTimes::Clock::now();
        const aerostab_status st = inst_.api().render_pull(inst_.get(), &outf, &produced);
        times_.plugin += StageTimes::since(t0);
        inst_.check(st, "render_pull");
        if (!produced) break;
        emit(outf);
    }
    if (!pending_.empty())
        runtime_error("the plugin gave back " + std::to_string(emitted_) + " of " + std::to_string(d_.frames) + " frames");
}

// A rendered frame (the oldest not yet written, frames come out in order) to the encoder, with its own pts.
void RenderPass::emit(const aerostab_frame& out) {
    if (pending_.empty() || out.index != emitted_)
        runtime_error("the plugin gave back frame " + std::to_string(out.index) + " where frame " +
                      std::to_string(emitted_) + " was due");
    auto [pts, duration] = pending_.front();
    pending_.pop_front();
    if (mask_) {
        inst_.check(inst_.api().render_mask(inst_.get(), out.index, mask_buf_.data(), vi_.width), "render_mask");
        mask_->write(out.index, mask_buf_.data(), vi_.width);
    }
    if (emitted_ > 0 && pts <= last_pts_) {  // damaged timestamps: the encoder needs them increasing
        pts = last_pts_ + 1;
        ++adjusted_;
    }
    const auto t0 = StageTimes::Clock::now();
    if (planar_) writer_->write_planes(pts, duration);
    else writer_->write(buf_.data(), vi_.width * 3, pts, duration);
    times_.encode += StageTimes::since(t0);
    last_pts_ = pts;
    ++emitted_;
}

// After the last frame: the counts checked, end_render, the encoder flushed and the file closed.
void RenderPass::finish() {
    progress_->done(d_.frames);
    check_interrupted();
    if (d_.frames == 0) runtime_error("no frame could be decoded from '" + o_.input + "'");
    if (expected_ >= 0 && d_.frames != expected_) count_differs(d_.frames);
    if (o_.stats) {
        times_.convert = reader_.convert_seconds() + writer_->convert_seconds();
        times_.decode -= reader_.convert_seconds();  // timed inside read() and write()
        times_.encode -= writer_->convert_seconds();
        plugin_text_ = plugin_stage_times(inst_);  // after the render loop, before end_render
    }
    inst_.check(inst_.api().end_render(inst_.get()), "end_render");
    const auto t0 = StageTimes::Clock::now();
    writer_->finish();
    times_.encode += StageTimes::since(t0);  // the encoder's flush is encoding too
}

void RenderPass::count_differs(int64_t got) const {
    const std::string count =
        std::string(got > expected_ ? "more than " : "") + std::to_string(got > expected_ ? expected_ : got);
    if (pass1_here_)
        runtime_error("pass 2 decoded " + count + " frames of '" + o_.input + "', pass 1 decoded " +
                      std::to_string(expected_) + ": the decoder does not give the same frames twice on this damaged input");
    runtime_error("pass 2 decoded " + count + " frames of '" + o_.input + "', but the log '" + log_ + "' has " +
                  std::to_string(expected_) + ": the log was made from another clip (or another version of it)");
}

void RenderPass::report() const {
    if (o_.stats) print_stats(2, d_.frames, times_, plugin_text_);
    if (!pass1_here_) {  // pass 1 did not run here: report what it would have
        report_warnings(o_, reader_.warnings(), 2);
        report_loss(o_, vi_, d_);
    }
    if (adjusted_ && !o_.quiet)
        std::fprintf(stderr, "aerohost: warning: %lld frames of '%s' had non-increasing timestamps; moved by 1 tick\n",
                     (long long)adjusted_, o_.input.c_str());
}

}  // namespace

Decoded run_pass2(const Options& o, const Instance& inst, media::VideoReader& reader, const std::string& temp,
                  const std::string& out, int64_t expected, const std::string& log) {
    return RenderPass(o, inst, reader, expected, log).run(temp, out);
}

}  // namespace aerohost
