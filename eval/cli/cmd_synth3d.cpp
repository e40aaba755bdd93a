// aeroeval synth --scene forward|orbit|low-hover — clips of a 2.5D town under a
// pinhole camera (world3d.hpp), with ground truth of movers and structure.
#include "args.hpp"
#include "commands.hpp"
#include "synth_io.hpp"
#include "video_io.hpp"

#include "aeroeval/lowpass.hpp"
#include "aeroeval/mot.hpp"
#include "aeroeval/shake.hpp"
#include "aeroeval/world3d.hpp"

#include "aerostab_common/atomic_file.hpp"

#include <opencv2/imgcodecs.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>

namespace aeroeval::cli {
namespace {

double secondsSince(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

struct Synth3DRequest {
    SynthFiles files;
    std::string scene;
    Scene3DConfig cfg;
    int crf = 20;
    int png_frame = -1;  // --png K:FILE, or -1
    std::string png_path;
    bool intended = false, quiet = false;
};

// The ground truth gathered while rendering.
struct Synth3DTruth {
    std::vector<MotRow> movers, parked, structure;
    double render_s = 0;  // ray casting only
};

Synth3DRequest parseRequest(const Args& a) {
    Synth3DRequest q;
    q.files = parseSynthFiles(a);
    q.scene = a.str("--scene", "");
    Scene3DConfig& cfg = q.cfg;
    cfg = scene3DPreset(q.scene);
    parseClipShape(a, cfg.size, cfg.frames, cfg.fps, cfg.seed);
    cfg.noise_sigma = a.num("--noise", cfg.noise_sigma);
    cfg.rot_shake_deg = a.num("--rot-shake", cfg.rot_shake_deg);
    cfg.pos_shake = a.num("--shake", cfg.pos_shake);
    parseMoverCounts(a, cfg.movers);
    q.crf = parseCrf(a, cfg.frames, cfg.fps);
    if (auto s = a.get("--png")) {
        const size_t c = s->find(':');
        if (c == std::string::npos) throw UsageError("--png: expected FRAME:FILE.png");
        q.png_frame = int(parseLong(s->substr(0, c), "--png"));
        q.png_path = s->substr(c + 1);
        if (q.png_frame < 0 || q.png_frame >= cfg.frames) throw UsageError("--png: frame out of range (0-based)");
    }
    q.intended = a.flag("--intended-only");
    q.quiet = a.flag("--quiet");
    return q;
}

// Renders and encodes every frame (under a temporary name until it is
// complete), collecting the boxes of movers and structure.
Synth3DTruth renderClip(const World3D& world, const Synth3DRequest& q, const std::string& preset) {
    const Scene3DConfig& cfg = q.cfg;
    media::WriterOptions wo = clipWriterOptions(cfg.size, cfg.fps, q.crf);
    wo.preset = preset;
    Synth3DTruth gt;
    aerostab_common::PendingFile part(q.files.out);
    {
        media::VideoWriter writer(part.temp(), wo);
        for (int k = 0; k < cfg.frames; ++k) {
            const auto r0 = std::chrono::steady_clock::now();
            const Frame3D fr = world.render(k, true, q.intended);
            gt.render_s += secondsSince(r0);
            for (const ObjectBox& b : fr.objects) (b.parked ? gt.parked : gt.movers).push_back(objectRow(b, k));
            for (const StructureBox& s : fr.structures) gt.structure.push_back(motRow(k, s.id, s.box, 1.0, s.cls, 1.0));
            if (k == q.png_frame && !cv::imwrite(q.png_path, fr.bgr))
                throw InputError("cannot write '" + q.png_path + "'");
            writer.write(fr.bgr.data, int(fr.bgr.step), k);
        }
        writer.finish();
    }
    std::string why;
    if (!part.commit(why)) throw InputError("cannot rename '" + part.temp() + "' to '" + q.files.out + "'");
    return gt;
}

void printSummary(const World3D& world, const Synth3DRequest& q, const Synth3DTruth& gt, double t_plan, double secs) {
    const Scene3DConfig& cfg = q.cfg;
    const std::string& out = q.files.out;
    const double mb = fileMegabytes(out);
    LowPassSpec lp;
    lp.window = defaultWindow(cfg.fps);
    const ShakeSummary sh = residualShake(world.groundPath(q.intended), cfg.size, lp);
    int nb = 0, nt = 0, np = 0;
    for (const StructureInfo& s : world.structures())
        (s.kind == StructureInfo::Building ? nb : s.kind == StructureInfo::Tree ? nt : np)++;
    std::printf("aeroeval synth: wrote %s (%s, %dx%d, %d frames, %g fps, crf %d, %.2f MB) in %.1f s\n", out.c_str(),
                q.scene.c_str(), cfg.size.width, cfg.size.height, cfg.frames, cfg.fps, q.crf, mb, secs);
    std::printf("world: %s as the ground; %d buildings, %d trees, %d poles; planning %.2f s, rendering %.1f ms/frame "
                "(%d threads)\n",
                q.files.image.c_str(), nb, nt, np, t_plan, 1000.0 * gt.render_s / cfg.frames, cv::getNumThreads());
    std::printf("camera: altitude %g, pitch %g deg, hfov %g deg; ground scale at the frame centre %.3f px per world unit\n",
                cfg.altitude, cfg.kind == Scene3DKind::Orbit ? std::atan2(cfg.orbit_radius, cfg.altitude) * 180 / M_PI
                                                             : cfg.pitch_deg,
                cfg.hfov_deg, world.nominalScale());
    std::printf("planted shake: yaw/pitch %g deg, roll %g deg, position %g units RMS; seed %llu%s\n", cfg.rot_shake_deg,
                cfg.roll_shake_deg, cfg.pos_shake, (unsigned long long)cfg.seed,
                q.intended ? " (rendered along the INTENDED path)" : "");
    std::printf("residual shake of the ground-plane path (aeroeval shake's metric, %s window %d): %.3f px (x %.3f, "
                "y %.3f), corner RMS %.3f px\n",
                lowPassName(lp.kind), lp.effectiveWindow(), sh.rms, sh.rms_x, sh.rms_y, sh.corner_rms);
    std::printf("objects: %d moving vehicles, %d large, %d people, %d parked; %zu mover boxes, %zu parked boxes, %zu "
                "structure boxes\n",
                cfg.movers.vehicles, cfg.movers.large, cfg.movers.people, cfg.movers.parked, gt.movers.size(),
                gt.parked.size(), gt.structure.size());
}

}  // namespace

int runSynth3D(const std::vector<std::string>& argv) {
    const Args a(argv,
                 {"--image", "-o", "--output", "--path-out", "--size", "--frames", "--fps", "--seed", "--noise",
                  "--crf", "--preset", "--vehicles", "--people", "--parked", "--large", "--gt-out", "--parked-out",
                  "--structure-out", "--scene", "--rot-shake", "--shake", "--png"},
                 {"--intended-only", "--quiet"});
    const Synth3DRequest q = parseRequest(a);

    const auto t0 = std::chrono::steady_clock::now();
    const cv::Mat still = readStill(q.files.image);
    std::unique_ptr<World3D> world;
    try {
        world = std::make_unique<World3D>(still, q.cfg);
    } catch (const std::invalid_argument& e) {
        throw UsageError(e.what());
    }
    const double t_plan = secondsSince(t0);
    if (auto p = a.get("--path-out")) writePathFile(*p, world->groundPath(false), world->groundPath(true));
    const Synth3DTruth gt = renderClip(*world, q, a.str("--preset", "medium"));
    if (auto p = a.get("--gt-out")) writeGroundTruth(*p, gt.movers);
    if (auto p = a.get("--parked-out")) writeGroundTruth(*p, gt.parked);
    if (auto p = a.get("--structure-out")) writeGroundTruth(*p, gt.structure);
    const double secs = secondsSince(t0);
    if (!q.quiet) printSummary(*world, q, gt, t_plan, secs);
    return 0;
}

}  // namespace aeroeval::cli
