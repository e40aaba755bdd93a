#include <gtest/gtest.h>

#include <algorithm>

#include "aerostab/analysis_log.hpp"

using namespace aerostab;

namespace {
AnalysisLog sample_log() {
    AnalysisLog log;
    log.width = 641;
    log.height = 481;
    log.fps_num = 30000;
    log.fps_den = 1001;
    log.analysis_width = 480;
    log.analysis_height = 360;
    log.params = {{"detector", "sift"}, {"ratio", "0.8"}, {"empty", ""}};
    for (int i = 0; i < 5; ++i) {
        FrameRecord f;
        f.index = i;
        f.time = i / 29.97;
        f.scale = 1.0 + i * 1e-4 / 3.0;
        f.angle = -0.001 * i / 7.0;
        f.tx = 0.1 * i + 1.0 / 3.0;
        f.ty = -2.0 / 7.0 * i;
        f.matches = 400 + i;
        f.inliers = 300 + i;
        f.confidence = 0.75 + i / 100.0;
        f.flags = i == 0 ? kFlagFirst : i == 3 ? kFlagFailed : kFlagNone;
        log.frames.push_back(f);
    }
    return log;
}

int error_line(const std::string& text) {
    try {
        parse_log(text);
    } catch (const LogError& e) {
        return e.line;
    }
    return -1;
}
}  // namespace

TEST(AnalysisLog, RoundTripIsExact) {
    const AnalysisLog a = sample_log();
    const AnalysisLog b = parse_log(format_log(a));
    EXPECT_EQ(b.width, a.width);
    EXPECT_EQ(b.height, a.height);
    EXPECT_EQ(b.fps_num, a.fps_num);
    EXPECT_EQ(b.fps_den, a.fps_den);
    EXPECT_EQ(b.analysis_width, a.analysis_width);
    EXPECT_EQ(b.analysis_height, a.analysis_height);
    EXPECT_EQ(b.params, a.params);
    ASSERT_EQ(b.frames.size(), a.frames.size());
    for (size_t i = 0; i < a.frames.size(); ++i) EXPECT_TRUE(a.frames[i] == b.frames[i]) << i;
    EXPECT_EQ(format_log(b), format_log(a));
}

TEST(AnalysisLog, DamageIsReportedWithItsLine) {
    const std::string good = format_log(sample_log());
    // Find the line of "frame 2" and corrupt it.
    std::vector<std::string> lines;
    size_t pos = 0;
    while (pos < good.size()) {
        const size_t e = good.find('\n', pos);
        lines.push_back(good.substr(pos, e - pos));
        pos = e + 1;
    }
    int frame2 = -1;
    for (size_t i = 0; i < lines.size(); ++i)
        if (lines[i].rfind("frame 2 ", 0) == 0) frame2 = static_cast<int>(i) + 1;
    ASSERT_GT(frame2, 0);
    auto with = [&](int line_no, const std::string& replacement) {
        std::string t;
        for (size_t i = 0; i < lines.size(); ++i) t += (int(i) + 1 == line_no ? replacement : lines[i]) + "\n";
        return t;
    };
    EXPECT_EQ(error_line(with(frame2, "frame 2 0.1 1.0 0 abc 0 10 5 0.5 -")), frame2);          // bad number
    EXPECT_EQ(error_line(with(frame2, "frame 2 0.1 1.0 0 0 0 10 5")), frame2);                   // short line
    EXPECT_EQ(error_line(with(frame2, "frame 7 0.1 1.0 0 0 0 10 5 0.5 -")), frame2);             // out of order
    EXPECT_EQ(error_line(with(frame2, "frame 2 0.1 1.0 0 0 0 10 50 0.5 -")), frame2);            // inliers > matches
    EXPECT_EQ(error_line(with(frame2, "frame 2 0.1 1.0 0 nan 0 10 5 0.5 -")), frame2);           // non-finite
    EXPECT_EQ(error_line(with(frame2, "frame 2 0.1 1.0 0 0 0 10 5 0.5 bogus")), frame2);         // unknown flag
    EXPECT_EQ(error_line(with(frame2, "garbage")), frame2);                                   // unknown record
    EXPECT_EQ(error_line(with(1, "aerostab-log 99")), 1);                                     // other version
    EXPECT_EQ(error_line(with(1, "vidstab trf 1")), 1);                                       // foreign file
    EXPECT_EQ(error_line(""), 0);                                                             // empty
    // Truncated: the header promises more frames than there are.
    EXPECT_GE(error_line(good.substr(0, good.rfind("frame 4"))), 1);
}

namespace {
// The sample with the stale-check fields: times, fingerprints, comments.
AnalysisLog checked_log() {
    AnalysisLog log = sample_log();
    log.times = LogTimes::Counted;
    log.fingerprints = FingerprintGrid{4, 2, "rgb"};
    log.comments = {"host: how the frames came", "a second note"};
    for (auto& f : log.frames)
        for (int i = 0; i < 8; ++i) f.fingerprint.push_back(static_cast<uint8_t>(f.index * 40 + i * 16 + 1));
    return log;
}
}  // namespace

TEST(AnalysisLog, StaleCheckFieldsRoundTrip) {
    const AnalysisLog a = checked_log();
    const std::string text = format_log(a);
    EXPECT_NE(text.find("\nframes 5\ntimes counted\n"), std::string::npos) << text;
    EXPECT_NE(text.find("\n# host: how the frames came\n# a second note\nfingerprints 4x2 rgb\n"), std::string::npos)
        << text;
    EXPECT_NE(text.find("\nfingerprint 1 2939495969798999\n"), std::string::npos) << text;
    const AnalysisLog b = parse_log(text);
    EXPECT_EQ(b.times, LogTimes::Counted);
    EXPECT_TRUE(b.fingerprints == a.fingerprints);
    EXPECT_TRUE(b.comments.empty()) << "comments are never read back";
    ASSERT_EQ(b.frames.size(), a.frames.size());
    for (size_t i = 0; i < a.frames.size(); ++i) EXPECT_TRUE(a.frames[i] == b.frames[i]) << i;
    EXPECT_EQ(format_log(parse_log(format_log(b))), format_log(b));
}

TEST(AnalysisLog, LogsWithoutTheStaleCheckFieldsLoadAsBefore) {
    const std::string text = format_log(sample_log());
    EXPECT_EQ(text.find("times"), std::string::npos);
    EXPECT_EQ(text.find("fingerprint"), std::string::npos);
    const AnalysisLog b = parse_log(text);
    EXPECT_EQ(b.times, LogTimes::Unknown);
    EXPECT_EQ(b.fingerprints.cols, 0);
    for (const auto& f : b.frames) EXPECT_TRUE(f.fingerprint.empty());
}

TEST(AnalysisLog, DamagedStaleCheckFieldsAreReportedWithTheirLine) {
    const std::string good = format_log(checked_log());
    const auto replaced = [&](const std::string& from, const std::string& to) {
        std::string t = good;
        const size_t p = t.find(from);
        EXPECT_NE(p, std::string::npos) << from;
        return p == std::string::npos ? t : t.replace(p, from.size(), to);
    };
    const auto line_of = [&](const std::string& what) {
        const size_t p = good.find(what);
        return 1 + static_cast<int>(std::count(good.begin(), good.begin() + static_cast<long>(p), '\n'));
    };
    const int times_line = line_of("times counted"), grid_line = line_of("fingerprints 4x2");
    const int fp1 = line_of("fingerprint 1 ");
    EXPECT_EQ(error_line(replaced("times counted", "times sometimes")), times_line);
    EXPECT_EQ(error_line(replaced("times counted", "times")), times_line);
    EXPECT_EQ(error_line(replaced("fingerprints 4x2 rgb", "fingerprints 4x2")), grid_line);
    EXPECT_EQ(error_line(replaced("fingerprints 4x2 rgb", "fingerprints 0x2 rgb")), grid_line);
    EXPECT_EQ(error_line(replaced("fingerprints 4x2 rgb", "fingerprints 4x2 R&B")), grid_line);
    EXPECT_EQ(error_line(replaced("fingerprint 1 2939495969798999", "fingerprint 1 29394959697989")), fp1);
    EXPECT_EQ(error_line(replaced("fingerprint 1 2939495969798999", "fingerprint 1 29394959697989zz")), fp1);
    EXPECT_EQ(error_line(replaced("fingerprint 1 2939495969798999", "fingerprint 0 2939495969798999")), fp1);
    EXPECT_EQ(error_line(replaced("fingerprint 1 2939495969798999", "fingerprint 9 2939495969798999")), fp1);
    EXPECT_GT(error_line(replaced("fingerprint 1 2939495969798999\n", "")), fp1 - 1) << "a frame without one";
    EXPECT_EQ(error_line(replaced("fingerprints 4x2 rgb\n", "")), grid_line + 1) << "fingerprint before the grid";
    EXPECT_EQ(error_line(good + "times host\n"), line_of("fingerprint 4 ") + 1) << "a second times line";
}

// A long log (20 MB for 10 minutes of 1080p) is handed on in pieces of about
// 64 KB, never as one text, and the pieces are the log.
TEST(AnalysisLog, LongLogIsWrittenInPiecesThatReadBack) {
    AnalysisLog a = sample_log();
    a.fingerprints = FingerprintGrid{8, 6, "y"};
    for (auto& f : a.frames) f.fingerprint.assign(48, 7);
    while (a.frames.size() < 3000) {
        FrameRecord f = a.frames[a.frames.size() % 4 + 1];
        f.index = static_cast<int64_t>(a.frames.size());
        f.flags = kFlagNone;
        for (int k = 0; k < 3; ++k) f.objects.push_back({k + 1, 10.5 + k, 20.25, 16, 9, 0.9, ObjectState::Measured});
        a.frames.push_back(f);
    }
    std::vector<std::string> pieces;
    ASSERT_TRUE(write_log(a, [&](std::string_view p) {
        pieces.emplace_back(p);
        return true;
    }));
    std::string whole;
    size_t largest = 0;
    for (const auto& p : pieces) {
        whole += p;
        largest = std::max(largest, p.size());
    }
    EXPECT_GT(whole.size(), size_t(1) << 20);
    EXPECT_GT(pieces.size(), whole.size() / 70000);
    EXPECT_LT(largest, size_t(70000));  // 64 KB and one frame's lines
    EXPECT_EQ(whole, format_log(a));
    const AnalysisLog b = parse_log(whole);
    ASSERT_EQ(b.frames.size(), a.frames.size());
    for (size_t i = 0; i < a.frames.size(); ++i) ASSERT_TRUE(a.frames[i] == b.frames[i]) << i;
}

// A sink that fails (a full disk) stops the writing at once.
TEST(AnalysisLog, FailingSinkStopsTheWriting) {
    AnalysisLog a = sample_log();
    while (a.frames.size() < 5000) {
        FrameRecord f = a.frames[1];
        f.index = static_cast<int64_t>(a.frames.size());
        a.frames.push_back(f);
    }
    int calls = 0;
    EXPECT_FALSE(write_log(a, [&](std::string_view) { return ++calls < 2; }));
    EXPECT_EQ(calls, 2);
}

// Line by line (pass 2 reading a file) gives what the whole text gives, errors included.
TEST(AnalysisLog, LineByLineParsesAsTheWholeText) {
    AnalysisLog a = sample_log();
    a.frames[2].objects.push_back({4, 1.5, 2.5, 10, 12, 0.5, ObjectState::Predicted});
    const std::string text = format_log(a);
    LogParser p;
    size_t pos = 0;
    while (pos < text.size()) {
        const size_t end = text.find('\n', pos);
        p.line(std::string_view(text).substr(pos, end - pos));
        pos = end + 1;
    }
    const AnalysisLog b = p.finish();
    EXPECT_EQ(format_log(b), text);

    LogParser truncated;
    const std::string head = text.substr(0, text.find("frame 3 "));
    pos = 0;
    while (pos < head.size()) {
        const size_t end = head.find('\n', pos);
        truncated.line(std::string_view(head).substr(pos, end - pos));
        pos = end + 1;
    }
    try {
        truncated.finish();
        ADD_FAILURE() << "a truncated log was accepted";
    } catch (const LogError& e) {
        EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
    }
}
