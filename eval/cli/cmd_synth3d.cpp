// aeroeval synth --scene forward|orbit|low-hover — clips of a 2.5D town under a
// pinhole camera (world3d.hpp), with ground truth of movers and structure.
#include "args.hpp"
#include "commands.hpp"
#include "video_io.hpp"

#include "aeroeval/lowpass.hpp"
#include "aeroeval/mot.hpp"
#include "aeroeval/path_csv.hpp"
#include "aeroeval/shake.hpp"
#include "aeroeval/world3d.hpp"

#include <opencv2/imgcodecs.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sys/stat.h>

namespace aeroeval::cli {
namespace {

cv::Size parseSize3(const std::string& s) {
    const size_t x = s.find_first_of("xX");
    if (x == std::string::npos) throw UsageError("--size: expected WxH, got '" + s + "'");
    const long w = parseLong(s.substr(0, x), "--size"), h = parseLong(s.substr(x + 1), "--size");
    if (w < 16 || h < 16 || w > 8192 || h > 8192) throw UsageError("--size: each side must be 16..8192");
    return cv::Size(int(w), int(h));
}

std::string partName(const std::string& path) {
    const size_t slash = path.find_last_of('/');
    const size_t dot = path.find_last_of('.');
    if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return path + ".part";
    return path.substr(0, dot) + ".part" + path.substr(dot);
}

MotRow motRow(int frame, int id, const cv::Rect2d& b, double consider, int cls, double vis) {
    MotRow r;
    r.frame = frame + 1;
    r.id = id;
    r.box = cv::Rect2d(b.x + 1.0, b.y + 1.0, b.width, b.height);
    r.conf = consider;
    r.cls = cls;
    r.visibility = vis;
    return r;
}

}  // namespace

int runSynth3D(const std::vector<std::string>& argv) {
    const Args a(argv,
                 {"--image", "-o", "--output", "--path-out", "--size", "--frames", "--fps", "--seed", "--noise",
                  "--crf", "--preset", "--vehicles", "--people", "--parked", "--large", "--gt-out", "--parked-out",
                  "--structure-out", "--scene", "--rot-shake", "--shake", "--png"},
                 {"--intended-only", "--quiet"});
    if (!a.positional().empty()) throw UsageError("unexpected argument '" + a.positional()[0] + "'");
    const auto image = a.get("--image");
    if (!image) throw UsageError("--image is required");
    auto out = a.get("-o");
    if (!out) out = a.get("--output");
    if (!out) throw UsageError("-o OUT.mp4 is required");
    if (media::output_format_for(*out).empty())
        throw UsageError("cannot tell the container from the output name '" + *out + "' (use .mp4, .mkv, .mov)");
    const std::string scene = a.str("--scene", "");
    Scene3DConfig cfg = scene3DPreset(scene);
    if (auto s = a.get("--size")) cfg.size = parseSize3(*s);
    cfg.frames = a.integer("--frames", cfg.frames);
    cfg.fps = a.num("--fps", cfg.fps);
    if (auto s = a.get("--seed")) {
        const long v = parseLong(*s, "--seed");
        if (v < 0) throw UsageError("--seed must be >= 0");
        cfg.seed = uint64_t(v);
    }
    cfg.noise_sigma = a.num("--noise", cfg.noise_sigma);
    cfg.rot_shake_deg = a.num("--rot-shake", cfg.rot_shake_deg);
    cfg.pos_shake = a.num("--shake", cfg.pos_shake);
    cfg.movers.vehicles = a.integer("--vehicles", cfg.movers.vehicles);
    cfg.movers.people = a.integer("--people", cfg.movers.people);
    cfg.movers.parked = a.integer("--parked", cfg.movers.parked);
    cfg.movers.large = a.integer("--large", cfg.movers.large);
    const int crf = a.integer("--crf", 20);
    if (crf < 0 || crf > 51) throw UsageError("--crf must be 0..51");
    if (cfg.frames < 1 || cfg.frames > 1000000) throw UsageError("--frames must be 1..1000000");
    if (!(cfg.fps > 0.0 && cfg.fps <= 1000.0)) throw UsageError("--fps must be in (0, 1000]");
    int png_frame = -1;
    std::string png_path;
    if (auto s = a.get("--png")) {
        const size_t c = s->find(':');
        if (c == std::string::npos) throw UsageError("--png: expected FRAME:FILE.png");
        png_frame = int(parseLong(s->substr(0, c), "--png"));
        png_path = s->substr(c + 1);
        if (png_frame < 0 || png_frame >= cfg.frames) throw UsageError("--png: frame out of range (0-based)");
    }
    const bool intended = a.flag("--intended-only"), quiet = a.flag("--quiet");

    const auto t0 = std::chrono::steady_clock::now();
    const cv::Mat still = readStill(*image);
    std::unique_ptr<World3D> world;
    try {
        world = std::make_unique<World3D>(still, cfg);
    } catch (const std::invalid_argument& e) {
        throw UsageError(e.what());
    }
    const double t_plan = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    if (auto p = a.get("--path-out")) {
        std::ofstream f(*p);
        if (!f) throw InputError("cannot write path CSV '" + *p + "'");
        writePathCsv(f, world->groundPath(false), world->groundPath(true));
        f.close();
        if (!f) throw InputError("cannot write path CSV '" + *p + "'");
    }

    media::WriterOptions wo;
    wo.width = cfg.size.width;
    wo.height = cfg.size.height;
    wo.format = media::PixelFormat::BGR24;
    wo.frame_rate = rationalFps(cfg.fps);
    wo.time_base = media::Rational{wo.frame_rate.den, wo.frame_rate.num};
    wo.crf = crf;
    wo.preset = a.str("--preset", "medium");
    std::vector<MotRow> movers, parked, structure;
    double t_render = 0;
    const std::string part = partName(*out);
    try {
        media::VideoWriter writer(part, wo);
        for (int k = 0; k < cfg.frames; ++k) {
            const auto r0 = std::chrono::steady_clock::now();
            const Frame3D fr = world->render(k, true, intended);
            t_render += std::chrono::duration<double>(std::chrono::steady_clock::now() - r0).count();
            for (const ObjectBox& b : fr.objects)
                (b.parked ? parked : movers)
                    .push_back(motRow(k, b.id, b.box, b.parked || b.consider ? 1.0 : 0.0,
                                      b.kind == ObjectKind::Vehicle ? 3 : 1, b.visibility));
            for (const StructureBox& s : fr.structures) structure.push_back(motRow(k, s.id, s.box, 1.0, s.cls, 1.0));
            if (k == png_frame && !cv::imwrite(png_path, fr.bgr)) throw InputError("cannot write '" + png_path + "'");
            writer.write(fr.bgr.data, int(fr.bgr.step), k);
        }
        writer.finish();
    } catch (...) {
        std::remove(part.c_str());
        throw;
    }
    if (std::rename(part.c_str(), out->c_str()) != 0) {
        std::remove(part.c_str());
        throw InputError("cannot rename '" + part + "' to '" + *out + "'");
    }
    auto write = [](const std::optional<std::string>& p, const std::vector<MotRow>& rows) {
        if (!p) return;
        std::ofstream f(*p);
        if (!f) throw InputError("cannot write ground truth '" + *p + "'");
        writeMotGroundTruth(f, rows);
        f.close();
        if (!f) throw InputError("cannot write ground truth '" + *p + "'");
    };
    write(a.get("--gt-out"), movers);
    write(a.get("--parked-out"), parked);
    write(a.get("--structure-out"), structure);
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (quiet) return 0;

    struct stat st {};
    const double mb = ::stat(out->c_str(), &st) == 0 ? st.st_size / 1e6 : 0.0;
    LowPassSpec lp;
    lp.window = defaultWindow(cfg.fps);
    const ShakeSummary gt = residualShake(world->groundPath(intended), cfg.size, lp);
    int nb = 0, nt = 0, np = 0;
    for (const StructureInfo& s : world->structures())
        (s.kind == StructureInfo::Building ? nb : s.kind == StructureInfo::Tree ? nt : np)++;
    std::printf("aeroeval synth: wrote %s (%s, %dx%d, %d frames, %g fps, crf %d, %.2f MB) in %.1f s\n", out->c_str(),
                scene.c_str(), cfg.size.width, cfg.size.height, cfg.frames, cfg.fps, crf, mb, secs);
    std::printf("world: %s as the ground; %d buildings, %d trees, %d poles; planning %.2f s, rendering %.1f ms/frame "
                "(%d threads)\n",
                image->c_str(), nb, nt, np, t_plan, 1000.0 * t_render / cfg.frames, cv::getNumThreads());
    std::printf("camera: altitude %g, pitch %g deg, hfov %g deg; ground scale at the frame centre %.3f px per world unit\n",
                cfg.altitude, cfg.kind == Scene3DKind::Orbit ? std::atan2(cfg.orbit_radius, cfg.altitude) * 180 / M_PI
                                                             : cfg.pitch_deg,
                cfg.hfov_deg, world->nominalScale());
    std::printf("planted shake: yaw/pitch %g deg, roll %g deg, position %g units RMS; seed %llu%s\n", cfg.rot_shake_deg,
                cfg.roll_shake_deg, cfg.pos_shake, (unsigned long long)cfg.seed,
                intended ? " (rendered along the INTENDED path)" : "");
    std::printf("residual shake of the ground-plane path (aeroeval shake's metric, %s window %d): %.3f px (x %.3f, "
                "y %.3f), corner RMS %.3f px\n",
                lowPassName(lp.kind), lp.effectiveWindow(), gt.rms, gt.rms_x, gt.rms_y, gt.corner_rms);
    std::printf("objects: %d moving vehicles, %d large, %d people, %d parked; %zu mover boxes, %zu parked boxes, %zu "
                "structure boxes\n",
                cfg.movers.vehicles, cfg.movers.large, cfg.movers.people, cfg.movers.parked, movers.size(),
                parked.size(), structure.size());
    return 0;
}

}  // namespace aeroeval::cli
