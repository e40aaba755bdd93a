// Questions about containers asked before any writing, and libav*'s own log level.
#include "libav_util.hpp"

#include <memory>

namespace media {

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

}  // namespace media
