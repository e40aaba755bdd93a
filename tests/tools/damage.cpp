// damage.cpp — aerostab_damage: makes damaged copies of a video for the
// reliability tests (tests/host/test_damaged_inputs.cpp).
//
//   aerostab_damage truncate IN OUT --fraction F
//       OUT = the first F (0 < F < 1) of IN's bytes: a recording cut off
//       mid-frame (for an .mp4 the index must come first, -movflags +faststart,
//       or nothing at all is readable).
//   aerostab_damage corrupt IN OUT --bytes N [--seed S] [--skip-packets K]
//       overwrites N distinct random bytes (each changed to another value)
//       inside the payloads of IN's video packets, never in the container's
//       own structures. The payloads are located with libavformat (packet
//       position and size, checked against the file's bytes); containers that
//       split packets (MPEG-TS) have no such byte range and are refused.
//       --skip-packets K leaves the first K video packets alone (default 0).
//   aerostab_damage drop IN OUT (--every K | --packets LIST)
//       remuxes IN (libavformat, streams copied) without some video packets:
//       --every K drops packets K-1, 2K-1, ... (every K-th, K >= 2);
//       --packets LIST drops the listed ones, e.g. 5,9,20-23. Packets are
//       counted from 0 in file order. The other packets keep their timestamps.
//   aerostab_damage freeze IN OUT --at I --count N
//       re-encodes IN (H.264, audio copied, timestamps kept) with frames
//       I+1 .. I+N showing frame I's picture: the camera feed froze while time
//       went on. Frame count and timestamps are unchanged.
//
// Each mode prints one line on stdout saying what it did. Exit status: 0 done,
// 1 runtime error, 2 usage error. Every message names the file and the call.

#include "aerostab_media/media.hpp"

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/avutil.h>
}

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <random>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

const char* const kUsage =
    "usage: aerostab_damage truncate IN OUT --fraction F\n"
    "       aerostab_damage corrupt  IN OUT --bytes N [--seed S] [--skip-packets K]\n"
    "       aerostab_damage drop     IN OUT (--every K | --packets LIST)\n"
    "       aerostab_damage freeze   IN OUT --at I --count N\n"
    "\n"
    "  truncate  keep the first fraction F (0 < F < 1) of IN's bytes\n"
    "  corrupt   overwrite N random bytes inside video packet payloads (seed S, default 1;\n"
    "            the first K video packets untouched, default 0); not for MPEG-TS\n"
    "  drop      remux without every K-th video packet (K >= 2), or without the listed\n"
    "            packets (0-based, file order, e.g. 5,9,20-23); timestamps kept\n"
    "  freeze    re-encode with frames I+1..I+N repeating frame I (timestamps kept)\n";

struct Usage : std::runtime_error {
    using std::runtime_error::runtime_error;
};
struct Failure : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// OUT once a mode has started writing it: removed again when the mode fails.
std::string g_started_out;

std::string av_text(int err) {
    char buf[AV_ERROR_MAX_STRING_SIZE] = {0};
    if (av_strerror(err, buf, sizeof buf) < 0) std::snprintf(buf, sizeof buf, "error %d", err);
    return buf;
}

[[noreturn]] void fail_av(const std::string& what, const std::string& file, int err, const char* call) {
    throw Failure(what + " '" + file + "': " + av_text(err) + " (" + call + ")");
}

// --- arguments ----------------------------------------------------------------

struct Args {
    std::string mode, in, out;
    std::vector<std::pair<std::string, std::string>> opts;  // --name value

    bool has(const std::string& name) const {
        for (const auto& o : opts)
            if (o.first == name) return true;
        return false;
    }
    std::string get(const std::string& name) const {
        for (const auto& o : opts)
            if (o.first == name) return o.second;
        throw Usage(mode + " needs " + name);
    }
    void only(std::initializer_list<const char*> allowed) const {
        for (const auto& o : opts) {
            bool ok = false;
            for (const char* a : allowed) ok = ok || o.first == a;
            if (!ok) throw Usage("option " + o.first + " does not apply to " + mode);
        }
    }
};

Args parse(int argc, char** argv) {
    if (argc < 2) throw Usage("no mode given");
    Args a;
    a.mode = argv[1];
    if (a.mode == "-h" || a.mode == "--help") return a;
    if (a.mode != "truncate" && a.mode != "corrupt" && a.mode != "drop" && a.mode != "freeze")
        throw Usage("unknown mode '" + a.mode + "' (truncate, corrupt, drop or freeze)");
    std::vector<std::string> pos;
    for (int i = 2; i < argc; ++i) {
        std::string s = argv[i];
        if (s.size() > 2 && s.compare(0, 2, "--") == 0) {
            if (i + 1 >= argc) throw Usage(s + " needs a value");
            a.opts.emplace_back(s, argv[++i]);
        } else {
            pos.push_back(s);
        }
    }
    if (pos.size() != 2) throw Usage(a.mode + " needs IN and OUT (got " + std::to_string(pos.size()) + " file names)");
    a.in = pos[0];
    a.out = pos[1];
    if (a.in == a.out) throw Usage("OUT must differ from IN");
    return a;
}

long long to_int(const std::string& name, const std::string& v, long long lo, long long hi) {
    char* end = nullptr;
    errno = 0;
    const long long n = std::strtoll(v.c_str(), &end, 10);
    if (v.empty() || *end || errno || n < lo || n > hi)
        throw Usage(name + " must be an integer " + std::to_string(lo) + ".." + std::to_string(hi) + ", got '" + v +
                    "'");
    return n;
}

// "5,9,20-23" -> {5, 9, 20, 21, 22, 23}
std::set<long long> to_list(const std::string& v) {
    std::set<long long> out;
    std::stringstream ss(v);
    std::string item;
    while (std::getline(ss, item, ',')) {
        const size_t dash = item.find('-', 1);
        if (dash == std::string::npos) {
            out.insert(to_int("--packets item", item, 0, 1LL << 40));
        } else {
            const long long a = to_int("--packets range start", item.substr(0, dash), 0, 1LL << 40);
            const long long b = to_int("--packets range end", item.substr(dash + 1), a, a + 1000000);
            for (long long k = a; k <= b; ++k) out.insert(k);
        }
    }
    if (out.empty()) throw Usage("--packets needs a list such as 5,9,20-23");
    return out;
}

// --- files ----------------------------------------------------------------------

std::string read_all(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    if (!f) throw Failure("cannot read '" + path + "': " + std::strerror(errno));
    std::string data((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    if (f.bad()) throw Failure("cannot read '" + path + "': read error");
    return data;
}

void write_all(const std::string& path, const char* data, size_t size) {
    g_started_out = path;
    std::ofstream f(path, std::ios::binary | std::ios::trunc);
    if (!f) throw Failure("cannot write '" + path + "': " + std::strerror(errno));
    f.write(data, std::streamsize(size));
    f.close();
    if (!f) throw Failure("cannot write '" + path + "': write error (disk full?)");
}

struct Input {
    AVFormatContext* fmt = nullptr;
    explicit Input(const std::string& path) {
        int ret = avformat_open_input(&fmt, path.c_str(), nullptr, nullptr);
        if (ret < 0) fail_av("cannot open", path, ret, "avformat_open_input");
        ret = avformat_find_stream_info(fmt, nullptr);
        if (ret < 0) fail_av("cannot read stream info of", path, ret, "avformat_find_stream_info");
    }
    ~Input() { avformat_close_input(&fmt); }
    Input(const Input&) = delete;
    Input& operator=(const Input&) = delete;
    int video_stream(const std::string& path) const {
        const int v = av_find_best_stream(fmt, AVMEDIA_TYPE_VIDEO, -1, -1, nullptr, 0);
        if (v < 0) throw Failure("no video stream in '" + path + "' (av_find_best_stream)");
        return v;
    }
};

struct Packet {
    AVPacket* p = av_packet_alloc();
    Packet() {
        if (!p) throw Failure("out of memory (av_packet_alloc)");
    }
    ~Packet() { av_packet_free(&p); }
    Packet(const Packet&) = delete;
    Packet& operator=(const Packet&) = delete;
};

// --- modes ----------------------------------------------------------------------

int do_truncate(const Args& a) {
    a.only({"--fraction"});
    const std::string fv = a.get("--fraction");
    char* end = nullptr;
    const double f = std::strtod(fv.c_str(), &end);
    if (fv.empty() || *end || !(f > 0.0 && f < 1.0))
        throw Usage("--fraction must be a number between 0 and 1 (exclusive), got '" + fv + "'");
    const std::string data = read_all(a.in);
    const size_t keep = size_t(std::floor(double(data.size()) * f));
    if (keep == 0 || keep >= data.size()) throw Usage("--fraction " + fv + " keeps no bytes or all of them");
    write_all(a.out, data.data(), keep);
    std::printf("truncate: kept %zu of %zu bytes of '%s'\n", keep, data.size(), a.in.c_str());
    return 0;
}

int do_corrupt(const Args& a) {
    a.only({"--bytes", "--seed", "--skip-packets"});
    const long long n = to_int("--bytes", a.get("--bytes"), 1, 100000000);
    const unsigned long long seed = a.has("--seed") ? (unsigned long long)to_int("--seed", a.get("--seed"), 0, 1LL << 62) : 1;
    const long long skip = a.has("--skip-packets") ? to_int("--skip-packets", a.get("--skip-packets"), 0, 1LL << 40) : 0;
    std::string data = read_all(a.in);

    // Where each video packet's payload lies in the file.
    struct Range {
        size_t begin, size;
    };
    std::vector<Range> ranges;
    long long packets = 0, unlocated = 0;
    {
        Input in(a.in);
        const int v = in.video_stream(a.in);
        Packet pkt;
        for (;;) {
            const int ret = av_read_frame(in.fmt, pkt.p);
            if (ret == AVERROR_EOF) break;
            if (ret < 0) fail_av("cannot read", a.in, ret, "av_read_frame");
            if (pkt.p->stream_index == v && pkt.p->size > 0) {
                if (packets++ >= skip) {
                    bool found = false;
                    const size_t size = size_t(pkt.p->size);
                    // The payload starts at pos (mp4/mov) or a few bytes after it (a Matroska block header).
                    for (int64_t off = 0; pkt.p->pos >= 0 && off < 64 && !found; ++off) {
                        const size_t b = size_t(pkt.p->pos + off);
                        if (b + size <= data.size() && std::memcmp(data.data() + b, pkt.p->data, size) == 0) {
                            ranges.push_back({b, size});
                            found = true;
                        }
                    }
                    if (!found) ++unlocated;
                }
            }
            av_packet_unref(pkt.p);
        }
    }
    size_t total = 0;
    for (const Range& r : ranges) total += r.size;
    if (ranges.empty() || unlocated > 0)
        throw Failure("cannot locate the video packet payloads of '" + a.in + "' in the file (" +
                      std::to_string(unlocated) + " of " + std::to_string(packets - std::min(packets, skip)) +
                      " not stored contiguously, as in MPEG-TS); use an .mp4, .mov or .mkv input");
    if ((unsigned long long)n > total)
        throw Usage("--bytes " + std::to_string(n) + " is more than the " + std::to_string(total) +
                    " payload bytes of '" + a.in + "'");

    std::mt19937_64 rng(seed);
    std::set<size_t> chosen;  // offsets into the concatenated payloads
    std::uniform_int_distribution<size_t> pick(0, total - 1);
    while (chosen.size() < size_t(n)) chosen.insert(pick(rng));
    std::set<size_t> touched;
    size_t ri = 0, base = 0;  // walk the ranges alongside the sorted offsets
    for (size_t off : chosen) {
        while (off >= base + ranges[ri].size) base += ranges[ri++].size;
        const size_t at = ranges[ri].begin + (off - base);
        const unsigned char x = (unsigned char)(1 + rng() % 255);  // never 0: the byte always changes
        data[at] = char((unsigned char)data[at] ^ x);
        touched.insert(ri);
    }
    write_all(a.out, data.data(), data.size());
    std::printf("corrupt: %lld bytes changed in %zu of %lld video packets of '%s' (seed %llu)\n", n, touched.size(),
                packets, a.in.c_str(), seed);
    return 0;
}

int do_drop(const Args& a) {
    a.only({"--every", "--packets"});
    if (a.has("--every") == a.has("--packets")) throw Usage("drop needs exactly one of --every K and --packets LIST");
    long long every = 0;
    std::set<long long> list;
    if (a.has("--every")) every = to_int("--every", a.get("--every"), 2, 1LL << 40);
    else list = to_list(a.get("--packets"));

    Input in(a.in);
    const int v = in.video_stream(a.in);
    AVFormatContext* oc = nullptr;
    int ret = avformat_alloc_output_context2(&oc, nullptr, nullptr, a.out.c_str());
    if (ret < 0 || !oc) throw Failure("cannot write '" + a.out + "': no container matches the name (avformat_alloc_output_context2)");
    struct OutGuard {
        AVFormatContext*& oc;
        ~OutGuard() {
            if (oc && !(oc->oformat->flags & AVFMT_NOFILE)) avio_closep(&oc->pb);
            avformat_free_context(oc);
        }
    } guard{oc};

    std::vector<int> map(in.fmt->nb_streams, -1);
    for (unsigned i = 0; i < in.fmt->nb_streams; ++i) {
        const AVStream* is = in.fmt->streams[i];
        const AVMediaType t = is->codecpar->codec_type;
        if (t != AVMEDIA_TYPE_VIDEO && t != AVMEDIA_TYPE_AUDIO && t != AVMEDIA_TYPE_SUBTITLE) continue;
        AVStream* os = avformat_new_stream(oc, nullptr);
        if (!os) fail_av("cannot write", a.out, AVERROR(ENOMEM), "avformat_new_stream");
        ret = avcodec_parameters_copy(os->codecpar, is->codecpar);
        if (ret < 0) fail_av("cannot write", a.out, ret, "avcodec_parameters_copy");
        os->codecpar->codec_tag = 0;
        os->time_base = is->time_base;
        os->avg_frame_rate = is->avg_frame_rate;
        os->sample_aspect_ratio = is->sample_aspect_ratio;
        os->disposition = is->disposition;
        for (int k = 0; k < is->nb_side_data; ++k) {
            const AVPacketSideData& sd = is->side_data[k];
            uint8_t* dst = av_stream_new_side_data(os, sd.type, sd.size);
            if (!dst) fail_av("cannot write", a.out, AVERROR(ENOMEM), "av_stream_new_side_data");
            std::memcpy(dst, sd.data, sd.size);
        }
        map[i] = os->index;
    }
    if (!(oc->oformat->flags & AVFMT_NOFILE)) {
        g_started_out = a.out;
        ret = avio_open(&oc->pb, a.out.c_str(), AVIO_FLAG_WRITE);
        if (ret < 0) fail_av("cannot write", a.out, ret, "avio_open");
    }
    ret = avformat_write_header(oc, nullptr);
    if (ret < 0) fail_av("cannot write", a.out, ret, "avformat_write_header");

    Packet pkt;
    long long index = 0, dropped = 0;
    std::string which;
    for (;;) {
        ret = av_read_frame(in.fmt, pkt.p);
        if (ret == AVERROR_EOF) break;
        if (ret < 0) fail_av("cannot read", a.in, ret, "av_read_frame");
        const int si = pkt.p->stream_index;
        if (si < 0 || si >= int(map.size()) || map[si] < 0) {
            av_packet_unref(pkt.p);
            continue;
        }
        if (si == v) {
            const long long k = index++;
            if (every ? (k + 1) % every == 0 : list.count(k) > 0) {
                ++dropped;
                if (which.size() < 200) which += (which.empty() ? "" : ",") + std::to_string(k);
                av_packet_unref(pkt.p);
                continue;
            }
        }
        AVStream* os = oc->streams[map[si]];
        av_packet_rescale_ts(pkt.p, in.fmt->streams[si]->time_base, os->time_base);
        pkt.p->stream_index = os->index;
        pkt.p->pos = -1;
        ret = av_interleaved_write_frame(oc, pkt.p);
        if (ret < 0) fail_av("cannot write", a.out, ret, "av_interleaved_write_frame");
    }
    if (!every)
        for (long long k : list)
            if (k >= index) throw Usage("--packets: '" + a.in + "' has only " + std::to_string(index) + " video packets (asked to drop " + std::to_string(k) + ")");
    ret = av_write_trailer(oc);
    if (ret < 0) fail_av("cannot write", a.out, ret, "av_write_trailer");
    if (!(oc->oformat->flags & AVFMT_NOFILE)) {
        avio_flush(oc->pb);
        if (oc->pb->error < 0) fail_av("cannot write", a.out, oc->pb->error, "avio_flush");
        ret = avio_closep(&oc->pb);
        if (ret < 0) fail_av("cannot write", a.out, ret, "avio_closep");
    }
    std::printf("drop: %lld of %lld video packets dropped from '%s': %s\n", dropped, index, a.in.c_str(),
                which.c_str());
    return 0;
}

int do_freeze(const Args& a) {
    a.only({"--at", "--count"});
    const long long at = to_int("--at", a.get("--at"), 0, 1LL << 40);
    const long long count = to_int("--count", a.get("--count"), 1, 1LL << 40);
    try {
        media::VideoReader r(a.in, media::PixelFormat::BGR24);
        const media::VideoInfo& vi = r.info();
        media::WriterOptions wo;
        wo.width = vi.width;
        wo.height = vi.height;
        wo.time_base = vi.time_base;
        wo.frame_rate = vi.frame_rate;
        wo.crf = 16;
        wo.preset = "veryfast";
        if (vi.has_audio) wo.copy_audio_from = a.in;
        media::keep_picture_properties(vi, wo);
        g_started_out = a.out;
        media::VideoWriter w(a.out, wo);
        media::Frame f;
        std::vector<uint8_t> held;
        long long n = 0;
        while (r.read(f)) {
            if (n == at) held = f.data;
            const bool frozen = n > at && n <= at + count;
            w.write(frozen ? held.data() : f.data.data(), f.stride, f.pts, f.duration);
            ++n;
        }
        w.finish();
        if (at + count >= n)
            throw Usage("--at " + std::to_string(at) + " --count " + std::to_string(count) + ": '" + a.in +
                        "' has only " + std::to_string(n) + " frames");
        std::printf("freeze: frames %lld..%lld of %lld repeat frame %lld of '%s'\n", at + 1, at + count, n, at,
                    a.in.c_str());
    } catch (const media::Error& e) {
        throw Failure(e.what());
    }
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    av_log_set_level(AV_LOG_ERROR);
    try {
        const Args a = parse(argc, argv);
        if (a.mode == "-h" || a.mode == "--help") {
            std::fputs(kUsage, stdout);
            return 0;
        }
        if (a.mode == "truncate") return do_truncate(a);
        if (a.mode == "corrupt") return do_corrupt(a);
        if (a.mode == "drop") return do_drop(a);
        return do_freeze(a);
    } catch (const Usage& e) {
        if (!g_started_out.empty()) std::remove(g_started_out.c_str());
        std::fprintf(stderr, "aerostab_damage: %s\n%s", e.what(), kUsage);
        return 2;
    } catch (const std::exception& e) {
        if (!g_started_out.empty()) std::remove(g_started_out.c_str());
        std::fprintf(stderr, "aerostab_damage: %s\n", e.what());
        return 1;
    }
}
