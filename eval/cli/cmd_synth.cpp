// aeroeval synth — a synthetic shaky aerial clip over a still, with its true path.
#include "args.hpp"
#include "commands.hpp"
#include "synth_io.hpp"
#include "video_io.hpp"

#include "aerostab_common/atomic_file.hpp"

#include "aeroeval/large_mover.hpp"
#include "aeroeval/lowpass.hpp"
#include "aeroeval/mot.hpp"
#include "aeroeval/movers.hpp"
#include "aeroeval/path_csv.hpp"
#include "aeroeval/shake.hpp"
#include "aeroeval/synth.hpp"
#include "aeroeval/world3d.hpp"

#include <memory>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <sys/stat.h>

namespace aeroeval::cli {

const char* const kSynthUsage =
    "usage: aeroeval synth --image STILL -o OUT.mp4 [options]\n"
    "\n"
    "A virtual camera looks down at STILL (the world). Its intended path is a smooth\n"
    "constant-rate pan/rotation/zoom; the true path adds UAV-like shake (sum of\n"
    "sinusoids of 0.5-3 Hz with random phases plus an AR(1) part, independently in\n"
    "x, y, rotation and scale, about the frame centre). The view scale is chosen so\n"
    "that every frame, shake included, stays inside the still. Frames are bicubic\n"
    "warps of the still plus Gaussian noise, encoded H.264 (libx264, yuv420p).\n"
    "\n"
    "options:\n"
    "  --image STILL        world image (required)\n"
    "  -o, --output OUT     output video, e.g. out.mp4 (required)\n"
    "  --path-out CSV       write the true and intended camera per frame (see below)\n"
    "  --size WxH           frame size (default 640x480)\n"
    "  --frames N           number of frames (default 300)\n"
    "  --fps F              frame rate (default 30)\n"
    "  --seed S             random seed (default 1); same seed = same clip\n"
    "  --shake PX           translational shake, RMS per axis, output px (default 2.5)\n"
    "  --rot-shake DEG      rotational shake, RMS, degrees (default 0.15)\n"
    "  --zoom-shake FRAC    scale shake, RMS, relative (default 0.003)\n"
    "  --pan DX[,DY]        intended pan, output px per frame (default 0.5,0)\n"
    "  --rot DEG            intended rotation rate, degrees per frame (default 0)\n"
    "  --zoom FRAC          intended zoom rate per frame, zoom(k) = (1+FRAC)^k (default 0)\n"
    "  --noise SIGMA        sensor noise, Gaussian sigma in 8-bit levels (default 1.5)\n"
    "  --crf N              libx264 CRF (default 20)\n"
    "  --preset P           libx264 preset (default medium)\n"
    "  --intended-only      render along the intended path (no shake), same geometry\n"
    "  --vehicles N         moving vehicles (default 0): 15-25 px long, 0.5-4 px/frame\n"
    "  --people N           moving people (default 0): 4-7 px, 0.3-1.2 px/frame\n"
    "  --parked N           parked vehicles (default 0): the same look, never move\n"
    "  --large N            large moving vehicles (default 0): 90-130 px long, 1-2 px/frame\n"
    "  --scene NAME         a preset of the options above (explicit options override it):\n"
    "                       hover    pan 0, shake 2.5 px / 0.15 deg / 0.3%, 10 vehicles,\n"
    "                                8 people, 6 parked\n"
    "                       pan      pan 1.5,0.4 px/frame + 0.02 deg/frame, the same shake,\n"
    "                                10 vehicles, 6 people, 6 parked\n"
    "                       handheld pan 0.5,0, shake 5 px / 0.4 deg / 0.6%, 8 vehicles,\n"
    "                                6 people, 4 parked\n"
    "                       static-movers  no pan, no shake (a fixed camera), 1 large\n"
    "                                vehicle, 8 vehicles, 6 people, 4 parked\n"
    "                       large-mover  a fixed camera (no shake) over a WEAKLY textured\n"
    "                                world (the still blurred, half its contrast) and one\n"
    "                                large textured object (0.5 x 0.8 of the frame = 40%, a\n"
    "                                patch of the still carrying most of the frame's corners)\n"
    "                                crossing it left to right (enters at 10% of the clip,\n"
    "                                gone at 90%); no other movers\n"
    "                       large-mover-pan  the same with a pan of 1.5,0 px/frame and the\n"
    "                                hover shake (2.5 px / 0.15 deg / 0.3%)\n"
    "                       forward, orbit, low-hover  scenes WITH DEPTH (parallax, see\n"
    "                                below): forward = oblique camera (45 deg from nadir)\n"
    "                                flying over a town at 1.5 units/frame; orbit = circling\n"
    "                                a point (50 deg oblique, 0.25 deg/frame); low-hover =\n"
    "                                nearly nadir (10 deg) over the roofs, swaying with the\n"
    "                                wind; 9 vehicles, 6 people (4-8 px), 4 parked each\n"
    "  --gt-out FILE        MOTChallenge ground truth of the MOVING objects (see below)\n"
    "  --parked-out FILE    the same format for the PARKED vehicles (kept out of --gt-out)\n"
    "  --world-out FILE     large-mover scenes: the weakly textured world, as an image\n"
    "  --quiet              print nothing on success\n"
    "\n"
    "path CSV: one header line, then per frame\n"
    "  frame,true_h00,...,true_h22,intended_h00,...,intended_h22\n"
    "  the 3x3 homographies world (still pixels) -> frame pixels, row-major, h22 = 1;\n"
    "  pixel centres at integer coordinates, (0,0) = centre of the top-left pixel.\n"
    "\n"
    "moving objects: placed in the world (still px) and drawn into it before the\n"
    "  camera warp, so shake moves them with the ground. Sizes and speeds are output\n"
    "  px at the nominal view scale. Vehicles drive along two perpendicular street\n"
    "  directions, straight or gently curved (radius >= 150 px); half of them in\n"
    "  pairs whose paths cross; about 30% of the others stop once (20-frame ramps,\n"
    "  stand 40-100 frames); fast ones enter and leave the view. People walk in any\n"
    "  direction (also in crossing pairs, some stop). Deterministic for the seed.\n"
    "ground truth (--gt-out, --parked-out): one line per object and frame in which\n"
    "  it is at least partly inside the frame:\n"
    "    frame,id,left,top,width,height,consider,class,visibility\n"
    "  frame 1-based; left/top 1-based as in MOTChallenge (a box starting at the left\n"
    "  edge of pixel column 0 has left = 1: write a cv::Rect r as r.x+1, r.y+1); the\n"
    "  axis-aligned box of the object's footprint (car rectangle, person ellipse; not\n"
    "  its shadow) in the rendered frame's pixels, clipped to the frame, 2 decimals;\n"
    "  class 3 = car, 1 = pedestrian (MOT17 numbering); visibility = share of the\n"
    "  box inside the frame; consider = 1 while the object moves (>= 0.2 px/frame)\n"
    "  and is >= 50% visible, else 0: aeroeval metrics ignores consider-0 boxes\n"
    "  (missing one is no miss, reporting one is no false alarm). Parked vehicles are\n"
    "  NOT in --gt-out, so a detector that reports them gets false positives;\n"
    "  --parked-out lists them (consider = 1) for analysis. Ids: moving vehicles\n"
    "  1..V, large vehicles next, then people, parked vehicles last.\n"
    "  large-mover scenes: the object comes after all of those (id 1 when alone),\n"
    "  class 3, consider 1 while >= 50% visible.\n"
    "\n"
    "scenes with depth (--scene forward|orbit|low-hover): a 2.5D town ray-cast under a\n"
    "  pinhole camera (hfov 65 deg). World units = STILL pixels; the ground z = 0 is STILL\n"
    "  (mirrored beyond its edges) with a street grid painted on; the blocks hold\n"
    "  buildings (20-120 high, roofs from STILL, windowed walls), trees (15-40) and street\n"
    "  lights (20-60). True camera = intended + shake of pan/tilt/roll and position.\n"
    "  Vehicles drive on the lanes (straight, some stop, half in crossing pairs), people\n"
    "  walk on the sidewalks; buildings and trees hide them. Options here: --size,\n"
    "  --frames, --fps, --seed, --noise, --vehicles, --people, --parked, --large,\n"
    "  --rot-shake DEG (pan and tilt, default 0.27), --shake UNITS (position, default\n"
    "  0.4, low-hover 0.3), --intended-only, --crf, --preset, and:\n"
    "  --path-out CSV       the GROUND-PLANE homographies (world z = 0 -> frame), true and\n"
    "                       intended, same format: exact for the ground only (roofs, trees\n"
    "                       and poles do not follow them: that is the parallax)\n"
    "  --gt-out, --parked-out  as above, but the box is that of the VISIBLE footprint\n"
    "                       pixels (2x2 samples per pixel) and visibility = visible samples /\n"
    "                       samples of the unoccluded footprint (frame edge, structure and\n"
    "                       other movers drawn over it all count)\n"
    "  --structure-out FILE the same format for every building (class 20), tree (21) and\n"
    "                       pole (22) visible in each frame: the box of its visible pixels,\n"
    "                       consider 1, visibility 1 (not computed); ids 1.. per primitive\n"
    "  --png K:FILE         also save frame K (0-based) as an image\n"
    "  About 0.1 s per 640x480 frame on one core (ray casting, 2x2 supersampling).\n";

namespace {

cv::Point2d parsePan(const std::string& s) {
    const size_t c = s.find(',');
    if (c == std::string::npos) return {parseDouble(s, "--pan"), 0.0};
    return {parseDouble(s.substr(0, c), "--pan"), parseDouble(s.substr(c + 1), "--pan")};
}

// What a scene adds beyond the options: the large textured mover.
struct SceneExtras {
    bool large_mover = false;
};

void applyScene(const std::string& name, SynthConfig& c, MoverConfig& m, SceneExtras& x) {
    if (name == "large-mover" || name == "large-mover-pan") {
        const bool pan = name == "large-mover-pan";
        c.pan = pan ? cv::Point2d(1.5, 0) : cv::Point2d(0, 0);
        if (!pan) c.shake_px = 0, c.rot_shake_deg = 0, c.zoom_shake = 0;
        x.large_mover = true;
    } else if (name == "hover") {
        c.pan = {0, 0};
        m.vehicles = 10, m.people = 8, m.parked = 6;
    } else if (name == "pan") {
        c.pan = {1.5, 0.4};
        c.rot_rate_deg = 0.02;
        m.vehicles = 10, m.people = 6, m.parked = 6;
    } else if (name == "handheld") {
        c.pan = {0.5, 0};
        c.shake_px = 5.0, c.rot_shake_deg = 0.4, c.zoom_shake = 0.006;
        m.vehicles = 8, m.people = 6, m.parked = 4;
    } else if (name == "static-movers") {
        c.pan = {0, 0};
        c.shake_px = 0, c.rot_shake_deg = 0, c.zoom_shake = 0;
        m.large = 1, m.vehicles = 8, m.people = 6, m.parked = 4;
    } else {
        throw UsageError("--scene must be hover, pan, handheld, static-movers, large-mover, large-mover-pan, "
                         "forward, orbit or low-hover, not '" + name + "'");
    }
}

// The clip's options (--scene first, the explicit options over it).
void parseConfig(const Args& a, SynthConfig& cfg, MoverConfig& mc, SceneExtras& x, int& crf) {
    if (auto sc = a.get("--scene")) applyScene(*sc, cfg, mc, x);
    parseClipShape(a, cfg.size, cfg.frames, cfg.fps, cfg.seed);
    cfg.shake_px = a.num("--shake", cfg.shake_px);
    cfg.rot_shake_deg = a.num("--rot-shake", cfg.rot_shake_deg);
    cfg.zoom_shake = a.num("--zoom-shake", cfg.zoom_shake);
    if (auto s = a.get("--pan")) cfg.pan = parsePan(*s);
    cfg.rot_rate_deg = a.num("--rot", cfg.rot_rate_deg);
    cfg.zoom_rate = a.num("--zoom", cfg.zoom_rate);
    cfg.noise_sigma = a.num("--noise", cfg.noise_sigma);
    crf = parseCrf(a, cfg.frames, cfg.fps);
    if (cfg.shake_px < 0 || cfg.rot_shake_deg < 0 || cfg.zoom_shake < 0 || cfg.noise_sigma < 0)
        throw UsageError("shake and noise amplitudes must be >= 0");
    if (cfg.size.width % 2 || cfg.size.height % 2)
        std::fprintf(stderr, "aeroeval synth: note: odd frame size, the writer encodes yuv444p\n");
    parseMoverCounts(a, mc);
    if (mc.vehicles < 0 || mc.people < 0 || mc.parked < 0 || mc.large < 0 ||
        mc.vehicles + mc.people + mc.parked + mc.large > 10000)
        throw UsageError("--vehicles/--people/--parked/--large must be >= 0 (at most 10000 objects)");
}

struct TruthCounts {
    int movers = 0, parked = 0;  // rows written
};

// The large mover's rows: id after every other object, class 3, considered while >= 50 % visible.
void addLargeMoverRows(const LargeMoverLayer& lm, int id, const MoverConfig& mc, const std::vector<Mat3>& rendered,
                       cv::Size size, std::vector<MotRow>& rows) {
    for (int k = 0; k < int(rendered.size()); ++k) {
        double vis = 0;
        const cv::Rect2d box = largeMoverBox(lm.plan(), rendered[k], size, k, vis);
        if (box.area() > 0) rows.push_back(motRow(k, id, box, vis >= mc.min_visibility ? 1.0 : 0.0, 3, vis));
    }
}

// --gt-out and --parked-out: the movers' boxes in every rendered frame.
TruthCounts writeObjectTruth(const ObjectLayer* objects, const LargeMoverLayer* large, const MoverConfig& mc,
                             const std::vector<Mat3>& rendered, const SynthConfig& cfg,
                             const std::optional<std::string>& gt_out, const std::optional<std::string>& parked_out) {
    TruthCounts n;
    if (!gt_out && !parked_out) return n;
    std::vector<MotRow> movers, parked;
    if (objects)
        for (int k = 0; k < cfg.frames; ++k)
            for (const ObjectBox& b : objectBoxes(objects->scene(), mc, rendered[k], cfg.size, k))
                (b.parked ? parked : movers).push_back(objectRow(b, k));
    if (large) {
        const int id = 1 + (objects ? int(objects->scene().objects.size()) : 0);
        addLargeMoverRows(*large, id, mc, rendered, cfg.size, movers);
    }
    if (gt_out) writeGroundTruth(*gt_out, movers);
    if (parked_out) writeGroundTruth(*parked_out, parked);
    n.movers = int(movers.size());
    n.parked = int(parked.size());
    return n;
}

// --world-out: the world the frames are warps of, written atomically.
void writeWorld(const std::string& path, const cv::Mat& world) {
    aerostab_common::PendingFile part(path);
    std::string why;
    if (!cv::imwrite(part.temp(), world) || !part.commit(why))
        throw InputError("cannot write the world image '" + path + "'");
}

void printSummary(const Args& a, const std::string& image, const std::string& out, cv::Size still,
                  const SynthConfig& cfg, const MoverConfig& mc, const SynthPath& path,
                  const std::vector<Mat3>& rendered, int crf, const TruthCounts& rows, double secs,
                  bool intended_only, const LargeMoverLayer* large) {
    const auto gt_out = a.get("--gt-out"), parked_out = a.get("--parked-out");
    const double mb = fileMegabytes(out);
    LowPassSpec lp;
    lp.window = defaultWindow(cfg.fps);
    const ShakeSummary gt = residualShake(rendered, cfg.size, lp);
    const double view_w = cfg.size.width / path.s0, view_h = cfg.size.height / path.s0;
    std::printf("aeroeval synth: wrote %s (%dx%d, %d frames, %g fps, crf %d, %.2f MB) in %.1f s\n", out.c_str(),
                cfg.size.width, cfg.size.height, cfg.frames, cfg.fps, crf, mb, secs);
    std::printf("still: %s %dx%d; view scale %.4f frame px per still px (a frame sees %.0f%% x %.0f%% of the still)\n",
                image.c_str(), still.width, still.height, path.s0, 100.0 * view_w / still.width,
                100.0 * view_h / still.height);
    std::printf("intended path: pan (%g, %g) px/frame, rotation %g deg/frame, zoom %g /frame\n", cfg.pan.x, cfg.pan.y,
                cfg.rot_rate_deg, cfg.zoom_rate);
    if (intended_only)
        std::printf("rendered along the INTENDED path (no shake); seed %llu\n", (unsigned long long)cfg.seed);
    else
        std::printf("planted shake (RMS over the clip): x %.3g px, y %.3g px, rotation %.3g deg, zoom %.3g %%; seed %llu\n",
                    cfg.shake_px, cfg.shake_px, cfg.rot_shake_deg, 100.0 * cfg.zoom_shake,
                    (unsigned long long)cfg.seed);
    std::printf("ground-truth residual shake of the rendered path (aeroeval shake's metric, %s window %d): "
                "%.3f px (x %.3f, y %.3f), corner RMS %.3f px\n",
                lowPassName(lp.kind), lp.effectiveWindow(), gt.rms, gt.rms_x, gt.rms_y, gt.corner_rms);
    std::printf("sensor noise sigma %g\n", cfg.noise_sigma);
    if (auto p = a.get("--path-out")) std::printf("path: %s\n", p->c_str());
    if (mc.any())
        std::printf("objects: %d moving vehicles, %d large vehicles, %d people, %d parked vehicles\n", mc.vehicles,
                    mc.large, mc.people, mc.parked);
    if (large)
        std::printf("large mover: %.0f x %.0f px (%.0f%% of the frame), %.2f px/frame across the intended view\n",
                    large->plan().size.width * path.s0, large->plan().size.height * path.s0,
                    100.0 * large->plan().size.area() * path.s0 * path.s0 / cfg.size.area(), large->plan().speed);
    if (gt_out) std::printf("ground truth (moving objects): %s, %d boxes\n", gt_out->c_str(), rows.movers);
    if (parked_out) std::printf("parked vehicles: %s, %d boxes\n", parked_out->c_str(), rows.parked);
}

}  // namespace

Args synthArgs(const std::vector<std::string>& argv) {
    return Args(argv,
                {"--image", "-o", "--output", "--path-out", "--size", "--frames", "--fps", "--seed", "--shake",
                 "--rot-shake", "--zoom-shake", "--pan", "--rot", "--zoom", "--noise", "--crf", "--preset",
                 "--vehicles", "--people", "--parked", "--large", "--gt-out", "--parked-out", "--scene", "--world-out"},
                {"--intended-only", "--quiet"});
}

void parseSynthConfig(const Args& a, SynthConfig& cfg, MoverConfig& mc) {
    int crf = 20;
    SceneExtras extras;  // the large-mover layer is not part of a photometric truth (shake --synth)
    parseConfig(a, cfg, mc, extras, crf);
}

int runSynth(const std::vector<std::string>& argv) {
    // Scenes with depth have their own renderer and options.
    for (size_t i = 0; i + 1 < argv.size(); ++i)
        if (argv[i] == "--scene" && isScene3DName(argv[i + 1])) return runSynth3D(argv);
    const Args a = synthArgs(argv);
    const SynthFiles files = parseSynthFiles(a);
    const std::optional<std::string> image = files.image, out = files.out;

    SynthConfig cfg;
    MoverConfig mc;
    SceneExtras extras;
    int crf = 20;
    parseConfig(a, cfg, mc, extras, crf);
    if (a.get("--world-out") && !extras.large_mover) throw UsageError("--world-out needs a large-mover scene");
    const bool intended_only = a.flag("--intended-only");
    const bool quiet = a.flag("--quiet");

    const auto t0 = std::chrono::steady_clock::now();
    const cv::Mat still = readStill(*image);
    SynthPath path;
    try {
        path = planPath(cfg, still.size());
    } catch (const std::invalid_argument& e) {
        throw UsageError(e.what());
    }
    const std::vector<Mat3>& rendered = intended_only ? path.intended : path.truth;
    const cv::Mat world = extras.large_mover ? weakWorld(still) : still;
    Renderer renderer(world, minScale(rendered));
    std::shared_ptr<const LargeMoverLayer> large;
    if (extras.large_mover) {
        large = std::make_shared<LargeMoverLayer>(planLargeMover(still, path));
        renderer.addLayer(large);
    }
    if (auto w = a.get("--world-out")) writeWorld(*w, world);
    std::shared_ptr<const ObjectLayer> objects;
    if (mc.any()) {
        objects = std::make_shared<ObjectLayer>(planObjects(mc, path, cfg.seed));
        renderer.addLayer(objects);
    }
    const auto gt_out = a.get("--gt-out"), parked_out = a.get("--parked-out");
    const TruthCounts rows = writeObjectTruth(objects.get(), large.get(), mc, rendered, cfg, gt_out, parked_out);

    if (auto p = a.get("--path-out")) writePathFile(*p, path.truth, path.intended);

    media::WriterOptions wo = clipWriterOptions(cfg.size, cfg.fps, crf);
    wo.preset = a.str("--preset", "medium");
    aerostab_common::PendingFile part(*out);  // beside OUT, removed unless complete
    {
        media::VideoWriter writer(part.temp(), wo);
        for (int k = 0; k < cfg.frames; ++k) {
            const cv::Mat frame = renderFrame(renderer, cfg, path, k, true, intended_only);
            writer.write(frame.data, int(frame.step), k);
        }
        writer.finish();
    }
    std::string why;
    if (!part.commit(why)) throw InputError("cannot rename '" + part.temp() + "' to '" + *out + "'");
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (quiet) return 0;

    printSummary(a, *image, *out, still.size(), cfg, mc, path, rendered, crf, rows, secs, intended_only, large.get());
    return 0;
}

}  // namespace aeroeval::cli
