#include "aerostab/analysis_log.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <tuple>

namespace aerostab {

bool FrameRecord::operator==(const FrameRecord& o) const {
    return index == o.index && time == o.time && scale == o.scale && angle == o.angle && tx == o.tx && ty == o.ty &&
           matches == o.matches && inliers == o.inliers && confidence == o.confidence && flags == o.flags &&
           objects == o.objects && fingerprint == o.fingerprint;
}

LogError::LogError(int line_no, const std::string& what)
    : std::runtime_error(line_no > 0 ? "analysis log line " + std::to_string(line_no) + ": " + what
                                     : "analysis log: " + what),
      line(line_no) {}

namespace {

// Shortest text that reads back to the same double, independent of locale.
std::string num(double v) {
    char buf[64];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, r.ptr);
}

std::string flags_text(uint32_t f) {
    std::string s;
    if (f & kFlagFirst) s += s.empty() ? "first" : ",first";
    if (f & kFlagFailed) s += s.empty() ? "failed" : ",failed";
    if (f & kFlagBlank) s += s.empty() ? "blank" : ",blank";
    if (f & kFlagLarge) s += s.empty() ? "large" : ",large";
    if (f & kFlagCut) s += s.empty() ? "cut" : ",cut";
    if (f & kFlagBridge) s += s.empty() ? "bridge" : ",bridge";
    return s.empty() ? "-" : s;
}

std::vector<std::string_view> split_ws(std::string_view line) {
    std::vector<std::string_view> out;
    size_t i = 0;
    while (i < line.size()) {
        // A CR separates too: "30\r\r" is 30 (only the last CR of a line is
        // its CRLF ending), so what format_log writes reads back the same.
        const auto blank = [](char c) { return c == ' ' || c == '\t' || c == '\r'; };
        while (i < line.size() && blank(line[i])) ++i;
        size_t j = i;
        while (j < line.size() && !blank(line[j])) ++j;
        if (j > i) out.push_back(line.substr(i, j - i));
        i = j;
    }
    return out;
}

template <typename T>
T parse_num(std::string_view s, int line, const char* what) {
    T v{};
    const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
    if (r.ec != std::errc() || r.ptr != s.data() + s.size())
        throw LogError(line, std::string("bad ") + what + " '" + std::string(s) + "'");
    if constexpr (std::is_floating_point_v<T>)
        if (!std::isfinite(v)) throw LogError(line, std::string("non-finite ") + what);
    return v;
}

uint32_t parse_flags(std::string_view s, int line) {
    if (s == "-") return kFlagNone;
    uint32_t f = 0;
    size_t i = 0;
    while (i <= s.size()) {
        size_t j = s.find(',', i);
        if (j == std::string_view::npos) j = s.size();
        const auto w = s.substr(i, j - i);
        if (w == "first") f |= kFlagFirst;
        else if (w == "failed") f |= kFlagFailed;
        else if (w == "blank") f |= kFlagBlank;
        else if (w == "large") f |= kFlagLarge;
        else if (w == "cut") f |= kFlagCut;
        else if (w == "bridge") f |= kFlagBridge;
        else throw LogError(line, "unknown flag '" + std::string(w) + "'");
        i = j + 1;
    }
    return f;
}

const char* times_text(LogTimes t) { return t == LogTimes::Counted ? "counted" : "host"; }

std::string hex_text(const std::vector<uint8_t>& v) {
    static const char* const kHex = "0123456789abcdef";
    std::string s;
    for (uint8_t b : v) {
        s += kHex[b >> 4];
        s += kHex[b & 15];
    }
    return s;
}

std::pair<int, int> parse_size(std::string_view s, int line, const char* what) {
    const auto x = s.find('x');
    if (x == std::string_view::npos) throw LogError(line, std::string(what) + " must be WxH");
    return {parse_num<int>(s.substr(0, x), line, what), parse_num<int>(s.substr(x + 1), line, what)};
}

// `fingerprints WxH source`: once, before any `fingerprint` line.
FingerprintGrid parse_grid(const std::vector<std::string_view>& t, int line, const AnalysisLog& log) {
    if (log.fingerprints.cols > 0) throw LogError(line, "a second 'fingerprints' line");
    FingerprintGrid g;
    std::tie(g.cols, g.rows) = parse_size(t[1], line, "fingerprint grid");
    if (g.cols < 1 || g.rows < 1 || g.cols > 64 || g.rows > 64) throw LogError(line, "fingerprint grid outside 1x1..64x64");
    for (char c : t[2])
        if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9'))) throw LogError(line, "bad fingerprint source");
    g.source = std::string(t[2]);
    return g;
}

// `fingerprint <frame> <hex>` of a frame already read.
void parse_fingerprint(const std::vector<std::string_view>& t, int line, AnalysisLog& log) {
    const FingerprintGrid& g = log.fingerprints;
    if (g.cols <= 0) throw LogError(line, "'fingerprint' before the 'fingerprints' line");
    const int64_t idx = parse_num<int64_t>(t[1], line, "fingerprint frame index");
    if (idx < 0 || idx >= static_cast<int64_t>(log.frames.size()))
        throw LogError(line, "fingerprint of frame " + std::string(t[1]) + ", which is not in the log (yet)");
    std::vector<uint8_t>& fp = log.frames[static_cast<size_t>(idx)].fingerprint;
    if (!fp.empty()) throw LogError(line, "a second fingerprint of frame " + std::string(t[1]));
    const std::string_view hex = t[2];
    if (hex.size() != static_cast<size_t>(2 * g.cols * g.rows))
        throw LogError(line, "fingerprint needs " + std::to_string(2 * g.cols * g.rows) + " hex digits, has " +
                                 std::to_string(hex.size()));
    const auto nib = [&](char c) {
        if (c >= '0' && c <= '9') return c - '0';
        if (c >= 'a' && c <= 'f') return c - 'a' + 10;
        throw LogError(line, "bad fingerprint digit '" + std::string(1, c) + "'");
    };
    fp.resize(hex.size() / 2);
    for (size_t i = 0; i < fp.size(); ++i) fp[i] = static_cast<uint8_t>(nib(hex[2 * i]) * 16 + nib(hex[2 * i + 1]));
}

// The records added for pass 2's stale-log check; false for any other key.
bool parse_stale_check_record(const std::vector<std::string_view>& t, int line, AnalysisLog& log) {
    const std::string_view key = t[0];
    const size_t fields = key == "times" ? 2 : key == "fingerprints" || key == "fingerprint" ? 3 : 0;
    if (fields == 0) return false;
    if (t.size() != fields)
        throw LogError(line, "'" + std::string(key) + "' needs " + std::to_string(fields - 1) + " field(s), has " +
                                 std::to_string(t.size() - 1));
    if (key == "fingerprints") {
        log.fingerprints = parse_grid(t, line, log);
    } else if (key == "fingerprint") {
        parse_fingerprint(t, line, log);
    } else {
        if (log.times != LogTimes::Unknown) throw LogError(line, "a second 'times' line");
        if (t[1] == "host") log.times = LogTimes::Host;
        else if (t[1] == "counted") log.times = LogTimes::Counted;
        else throw LogError(line, "unknown times '" + std::string(t[1]) + "' (host|counted)");
    }
    return true;
}

}  // namespace

namespace {

// Text is handed to the sink in pieces of about this size, so a long clip's
// log never exists whole in memory (20 MB for 10 minutes of 1080p).
constexpr size_t kChunk = 1 << 16;

class ChunkWriter {
public:
    explicit ChunkWriter(const LogSink& sink) : sink_(sink) {}
    std::ostringstream& out() { return o_; }
    // Hands the buffered text on when it is large enough (or `force`).
    bool flush(bool force = false) {
        if (!ok_) return false;
        if (!force && static_cast<size_t>(o_.tellp()) < kChunk) return true;
        const std::string text = o_.str();
        ok_ = text.empty() || sink_(text);
        o_.str(std::string());
        return ok_;
    }

private:
    const LogSink& sink_;
    std::ostringstream o_;
    bool ok_ = true;
};

}  // namespace

bool write_log(const AnalysisLog& log, const LogSink& sink) {
    ChunkWriter w(sink);
    std::ostringstream& o = w.out();
    o << "aerostab-log " << kLogVersion << "\n"
      << "# written by aerostab pass 1; pass 2 replays it. Motion of frame k maps frame k-1 to frame k,\n"
      << "# in full-resolution pixels relative to the frame centre.\n"
      << "width " << log.width << "\n"
      << "height " << log.height << "\n"
      << "fps " << log.fps_num << "/" << log.fps_den << "\n"
      << "frames " << log.frames.size() << "\n";
    if (log.times != LogTimes::Unknown) o << "times " << times_text(log.times) << "\n";
    o << "analysis " << log.analysis_width << "x" << log.analysis_height << "\n";
    for (const auto& [k, v] : log.params) o << "param " << k << " " << (v.empty() ? "-" : v) << "\n";
    o << "# index time scale angle_rad tx ty matches inliers confidence flags\n";
    bool any_objects = false;
    for (const auto& f : log.frames) any_objects = any_objects || !f.objects.empty();
    if (any_objects) o << "# object frame track_id x y w h confidence measured|predicted (input pixels, top-left)\n";
    for (const auto& f : log.frames) {
        o << "frame " << f.index << " " << num(f.time) << " " << num(f.scale) << " " << num(f.angle) << " " << num(f.tx) << " "
          << num(f.ty) << " " << f.matches << " " << f.inliers << " " << num(f.confidence) << " "
          << flags_text(f.flags) << "\n";
        for (const auto& b : f.objects)
            o << "object " << f.index << " " << b.track_id << " " << num(b.x) << " " << num(b.y) << " " << num(b.w) << " "
              << num(b.h) << " " << num(b.confidence) << " "
              << (b.state == ObjectState::Measured ? "measured" : "predicted") << "\n";
        if (!w.flush()) return false;
    }
    // The fingerprint block at the end: the host's comments, the grid, one line per frame.
    for (const auto& c : log.comments) o << "# " << c << "\n";
    const FingerprintGrid& g = log.fingerprints;
    if (g.cols > 0) {
        o << "fingerprints " << g.cols << "x" << g.rows << " " << g.source << "\n"
          << "# fingerprint frame mean_luma_per_block (2 hex digits a block, " << g.cols << " a row, rows top to bottom)\n";
        for (const auto& f : log.frames) {
            o << "fingerprint " << f.index << " " << hex_text(f.fingerprint) << "\n";
            if (!w.flush()) return false;
        }
    }
    return w.flush(true);
}

std::string format_log(const AnalysisLog& log) {
    std::string text;
    write_log(log, [&](std::string_view piece) {
        text.append(piece);
        return true;
    });
    return text;
}

namespace {

using Tokens = std::vector<std::string_view>;

void want_fields(const Tokens& t, size_t n, int line_no) {
    if (t.size() != n)
        throw LogError(line_no, "'" + std::string(t[0]) + "' needs " + std::to_string(n - 1) + " field(s), has " +
                                    std::to_string(t.size() - 1));
}

void parse_frame_record(const Tokens& t, int line_no, AnalysisLog& log) {
    want_fields(t, 11, line_no);
    FrameRecord f;
    f.index = parse_num<int64_t>(t[1], line_no, "frame index");
    if (f.index != static_cast<int64_t>(log.frames.size()))
        throw LogError(line_no, "frame " + std::string(t[1]) + " out of order, expected " +
                                    std::to_string(log.frames.size()));
    f.time = parse_num<double>(t[2], line_no, "time");
    f.scale = parse_num<double>(t[3], line_no, "scale");
    f.angle = parse_num<double>(t[4], line_no, "angle");
    f.tx = parse_num<double>(t[5], line_no, "tx");
    f.ty = parse_num<double>(t[6], line_no, "ty");
    f.matches = parse_num<int>(t[7], line_no, "match count");
    f.inliers = parse_num<int>(t[8], line_no, "inlier count");
    f.confidence = parse_num<double>(t[9], line_no, "confidence");
    f.flags = parse_flags(t[10], line_no);
    if (!(f.scale > 0.0)) throw LogError(line_no, "scale must be positive");
    if (f.matches < 0 || f.inliers < 0 || f.inliers > f.matches)
        throw LogError(line_no, "inconsistent match/inlier counts");
    if (f.confidence < 0.0 || f.confidence > 1.0) throw LogError(line_no, "confidence outside 0..1");
    log.frames.push_back(f);
}

void parse_object_record(const Tokens& t, int line_no, AnalysisLog& log) {
    want_fields(t, 9, line_no);
    if (log.frames.empty()) throw LogError(line_no, "'object' before the first 'frame' line");
    FrameRecord& f = log.frames.back();
    const int64_t idx = parse_num<int64_t>(t[1], line_no, "object frame index");
    if (idx != f.index)
        throw LogError(line_no, "object of frame " + std::string(t[1]) + " after the line of frame " +
                                    std::to_string(f.index));
    ObjectRecord b;
    b.track_id = parse_num<int>(t[2], line_no, "track id");
    if (b.track_id < 1) throw LogError(line_no, "track id must be >= 1");
    for (const auto& o : f.objects)
        if (o.track_id == b.track_id)
            throw LogError(line_no, "track " + std::to_string(b.track_id) + " twice in frame " + std::to_string(f.index));
    b.x = parse_num<double>(t[3], line_no, "box x");
    b.y = parse_num<double>(t[4], line_no, "box y");
    b.w = parse_num<double>(t[5], line_no, "box width");
    b.h = parse_num<double>(t[6], line_no, "box height");
    if (!(b.w > 0.0) || !(b.h > 0.0)) throw LogError(line_no, "box width and height must be positive");
    b.confidence = parse_num<double>(t[7], line_no, "object confidence");
    if (b.confidence < 0.0 || b.confidence > 1.0) throw LogError(line_no, "object confidence outside 0..1");
    if (t[8] == "measured") b.state = ObjectState::Measured;
    else if (t[8] == "predicted") b.state = ObjectState::Predicted;
    else throw LogError(line_no, "unknown object state '" + std::string(t[8]) + "' (measured|predicted)");
    f.objects.push_back(b);
}

// What the header lines must have said by the end.
using HeaderSeen = LogParser::Seen;

// "A<sep>B" as its two parts; LogError(why) without the separator.
std::pair<std::string_view, std::string_view> split_pair(std::string_view v, char sep, int line_no, const char* why) {
    const auto at = v.find(sep);
    if (at == std::string_view::npos) throw LogError(line_no, why);
    return {v.substr(0, at), v.substr(at + 1)};
}

// width, height, fps, frames, analysis; false for another key.
bool parse_header_record(const Tokens& t, int line_no, AnalysisLog& log, HeaderSeen& seen) {
    const auto& key = t[0];
    if (key == "width" || key == "height") {
        want_fields(t, 2, line_no);
        const std::string name(key);
        const int v = parse_num<int>(t[1], line_no, name.c_str());
        if (v <= 0) throw LogError(line_no, name + " must be positive");
        (key == "width" ? log.width : log.height) = v;
        (key == "width" ? seen.width : seen.height) = true;
    } else if (key == "fps") {
        want_fields(t, 2, line_no);
        const auto [num, den] = split_pair(t[1], '/', line_no, "fps must be num/den");
        log.fps_num = parse_num<int>(num, line_no, "fps numerator");
        log.fps_den = parse_num<int>(den, line_no, "fps denominator");
        if (log.fps_num < 0 || log.fps_den <= 0) throw LogError(line_no, "fps out of range");
        seen.fps = true;
    } else if (key == "frames") {
        want_fields(t, 2, line_no);
        seen.declared_frames = parse_num<int64_t>(t[1], line_no, "frame count");
        if (seen.declared_frames < 0) throw LogError(line_no, "negative frame count");
    } else if (key == "analysis") {
        want_fields(t, 2, line_no);
        const auto [w, h] = split_pair(t[1], 'x', line_no, "analysis size must be WxH");
        log.analysis_width = parse_num<int>(w, line_no, "analysis width");
        log.analysis_height = parse_num<int>(h, line_no, "analysis height");
    } else {
        return false;
    }
    return true;
}

void parse_magic(const Tokens& t, int line_no) {
    if (t[0] != "aerostab-log" || t.size() != 2) throw LogError(line_no, "not an aerostab analysis log");
    const int v = parse_num<int>(t[1], line_no, "version");
    if (v != kLogVersion)
        throw LogError(line_no, "log format version " + std::to_string(v) + ", this build reads version " +
                                    std::to_string(kLogVersion));
}

// After the last line: every header given, as many frames as declared, every fingerprint.
void check_complete(const AnalysisLog& log, const HeaderSeen& seen, int line_no) {
    if (!seen.magic) throw LogError(0, "empty file, not an aerostab analysis log");
    if (!seen.width || !seen.height) throw LogError(0, "missing width/height header");
    if (!seen.fps) throw LogError(0, "missing fps header");
    if (seen.declared_frames < 0) throw LogError(0, "missing 'frames' header");
    if (seen.declared_frames != static_cast<int64_t>(log.frames.size()))
        throw LogError(line_no, "log is truncated or padded: header says " + std::to_string(seen.declared_frames) +
                                    " frames, found " + std::to_string(log.frames.size()));
    if (log.fingerprints.cols > 0)
        for (const auto& f : log.frames)
            if (f.fingerprint.empty()) throw LogError(line_no, "frame " + std::to_string(f.index) + " has no fingerprint");
}

}  // namespace

void LogParser::line(std::string_view line) {
    ++line_no_;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (line.find('\0') != std::string_view::npos) throw LogError(line_no_, "binary data");
    const auto t = split_ws(line);
    if (t.empty() || t[0][0] == '#') return;
    if (!seen_.magic) {
        parse_magic(t, line_no_);
        seen_.magic = true;
    } else if (t[0] == "frame") {
        parse_frame_record(t, line_no_, log_);
    } else if (t[0] == "object") {
        parse_object_record(t, line_no_, log_);
    } else if (parse_header_record(t, line_no_, log_, seen_) || parse_stale_check_record(t, line_no_, log_)) {
        // header lines; times, fingerprints, fingerprint
    } else if (t[0] == "param") {
        want_fields(t, 3, line_no_);
        log_.params.emplace_back(std::string(t[1]), t[2] == "-" ? std::string() : std::string(t[2]));
    } else {
        throw LogError(line_no_, "unknown record '" + std::string(t[0]) + "'");
    }
}

AnalysisLog LogParser::finish() {
    check_complete(log_, seen_, line_no_);
    return std::move(log_);
}

AnalysisLog parse_log(std::string_view text) {
    LogParser parser;
    size_t pos = 0;
    while (pos < text.size()) {
        size_t end = text.find('\n', pos);
        if (end == std::string_view::npos) end = text.size();
        parser.line(text.substr(pos, end - pos));
        pos = end + 1;
    }
    return parser.finish();
}

}  // namespace aerostab
