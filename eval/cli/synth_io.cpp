#include "synth_io.hpp"

#include "video_io.hpp"

#include "aeroeval/path_csv.hpp"

#include <fstream>
#include <sys/stat.h>

namespace aeroeval::cli {
namespace {

uint64_t parseSeed(const Args& a, uint64_t def) {
    const auto s = a.get("--seed");
    if (!s) return def;
    const long v = parseLong(*s, "--seed");
    if (v < 0) throw UsageError("--seed must be >= 0");
    return uint64_t(v);
}

}  // namespace

cv::Size parseSize(const std::string& s) {
    const size_t x = s.find_first_of("xX");
    if (x == std::string::npos) throw UsageError("--size: expected WxH, got '" + s + "'");
    const long w = parseLong(s.substr(0, x), "--size"), h = parseLong(s.substr(x + 1), "--size");
    if (w < 16 || h < 16 || w > 8192 || h > 8192) throw UsageError("--size: each side must be 16..8192");
    return cv::Size(int(w), int(h));
}

SynthFiles parseSynthFiles(const Args& a) {
    if (!a.positional().empty()) throw UsageError("unexpected argument '" + a.positional()[0] + "'");
    const auto image = a.get("--image");
    if (!image) throw UsageError("--image is required");
    auto out = a.get("-o");
    if (!out) out = a.get("--output");
    if (!out) throw UsageError("-o OUT.mp4 is required");
    if (media::output_format_for(*out).empty())
        throw UsageError("cannot tell the container from the output name '" + *out + "' (use .mp4, .mkv, .mov)");
    return {*image, *out};
}

void parseClipShape(const Args& a, cv::Size& size, int& frames, double& fps, uint64_t& seed) {
    if (auto s = a.get("--size")) size = parseSize(*s);
    frames = a.integer("--frames", frames);
    fps = a.num("--fps", fps);
    seed = parseSeed(a, seed);
}

void parseMoverCounts(const Args& a, MoverConfig& m) {
    m.vehicles = a.integer("--vehicles", m.vehicles);
    m.people = a.integer("--people", m.people);
    m.parked = a.integer("--parked", m.parked);
    m.large = a.integer("--large", m.large);
}

int parseCrf(const Args& a, int frames, double fps) {
    const int crf = a.integer("--crf", 20);
    if (crf < 0 || crf > 51) throw UsageError("--crf must be 0..51");
    if (frames < 1 || frames > 1000000) throw UsageError("--frames must be 1..1000000");
    if (!(fps > 0.0 && fps <= 1000.0)) throw UsageError("--fps must be in (0, 1000]");
    return crf;
}

MotRow motRow(int k, int id, const cv::Rect2d& box, double consider, int cls, double visibility) {
    MotRow r;
    r.frame = k + 1;
    r.id = id;
    r.box = cv::Rect2d(box.x + 1.0, box.y + 1.0, box.width, box.height);
    r.conf = consider;
    r.cls = cls;
    r.visibility = visibility;
    return r;
}

MotRow objectRow(const ObjectBox& b, int k) {
    return motRow(k, b.id, b.box, b.parked || b.consider ? 1.0 : 0.0, b.kind == ObjectKind::Vehicle ? 3 : 1,
                  b.visibility);
}

void writeGroundTruth(const std::string& path, const std::vector<MotRow>& rows) {
    std::ofstream f(path);
    if (!f) throw InputError("cannot write ground truth '" + path + "'");
    writeMotGroundTruth(f, rows);
    f.close();
    if (!f) throw InputError("cannot write ground truth '" + path + "'");
}

void writePathFile(const std::string& path, const std::vector<Mat3>& truth, const std::vector<Mat3>& intended) {
    std::ofstream f(path);
    if (!f) throw InputError("cannot write path CSV '" + path + "'");
    writePathCsv(f, truth, intended);
    f.close();
    if (!f) throw InputError("cannot write path CSV '" + path + "'");
}

double fileMegabytes(const std::string& path) {
    struct stat st {};
    return ::stat(path.c_str(), &st) == 0 ? st.st_size / 1e6 : 0.0;
}

}  // namespace aeroeval::cli
