// Scenes with depth (world3d.hpp): the camera and the ray caster agree, the
// ground-plane homography holds for the ground and not above it (parallax),
// the movers' ground truth matches what is rendered, occlusion lowers
// visibility, and a seed gives the same frames. Small clips, in memory.
#include "eval_test_util.hpp"

#include "aeroeval/path_csv.hpp"
#include "aeroeval/world3d.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

using namespace aeroeval;
using aeroeval_test::aeroStill;

namespace {

Scene3DConfig smallScene(const std::string& name, uint64_t seed = 3) {
    Scene3DConfig c = scene3DPreset(name);
    c.size = cv::Size(320, 240);
    c.frames = 48;
    c.seed = seed;
    return c;
}

// One forward world with many movers (occlusion behind buildings is then
// certain within the clip), built once.
const World3D& forwardWorld() {
    static const World3D w = [] {
        Scene3DConfig c = smallScene("forward");
        c.movers.vehicles = 30;
        c.movers.people = 10;
        return World3D(aeroStill(), c);
    }();
    return w;
}

// Same world, frames rendered once without noise.
const std::vector<Frame3D>& forwardFrames() {
    static const std::vector<Frame3D> frames = [] {
        std::vector<Frame3D> f;
        for (int k = 0; k < forwardWorld().frames(); k += 6) f.push_back(forwardWorld().render(k, false));
        return f;
    }();
    return frames;
}

}  // namespace

TEST(World3D, PresetsAndNames) {
    for (const char* n : {"forward", "orbit", "low-hover"}) {
        EXPECT_TRUE(isScene3DName(n));
        EXPECT_NO_THROW(scene3DPreset(n));
    }
    EXPECT_FALSE(isScene3DName("hover"));
    EXPECT_THROW(scene3DPreset("hover"), std::invalid_argument);
    Scene3DConfig bad = smallScene("forward");
    bad.altitude = 100;  // below the tallest buildings
    EXPECT_THROW(World3D(aeroStill(), bad), std::invalid_argument);
}

TEST(World3D, RoofPointsProjectToThePixelWhoseRayHitsThem) {
    const World3D& w = forwardWorld();
    const Camera3D& cam = w.camera(10);
    int checked = 0;
    for (const StructureInfo& s : w.structures()) {
        if (s.kind != StructureInfo::Building) continue;
        const cv::Vec3d roof(s.centre.x, s.centre.y, s.height);
        cv::Point2d px;
        if (!cam.project(roof, px) || px.x < 0 || px.y < 0 || px.x > 319 || px.y > 239) continue;
        const Hit h = w.cast(cam.centre, cam.ray(px));
        ASSERT_NE(h.kind, Hit::None);
        if (h.kind != Hit::Structure || h.structure != s.id - 1) continue;  // hidden by a nearer structure
        EXPECT_TRUE(h.roof);
        EXPECT_LT(cv::norm(h.point - roof), 0.05) << "building " << s.id;
        ++checked;
    }
    EXPECT_GE(checked, 5);
    // And the other way round: every hit projects back to its pixel.
    for (int y = 5; y < 240; y += 23)
        for (int x = 7; x < 320; x += 29) {
            const Hit h = w.cast(cam.centre, cam.ray(cv::Point2d(x, y)));
            ASSERT_NE(h.kind, Hit::None);
            cv::Point2d q;
            ASSERT_TRUE(cam.project(h.point, q));
            EXPECT_LT(cv::norm(q - cv::Point2d(x, y)), 1e-3);
        }
}

TEST(World3D, PathCsvGroundHomographyMapsGroundPointsToTheirPixels) {
    const World3D& w = forwardWorld();
    std::stringstream csv;
    writePathCsv(csv, w.groundPath(false), w.groundPath(true));
    const PathRecord rec = readPathCsv(csv);
    ASSERT_EQ(int(rec.truth.size()), w.frames());
    int ground = 0;
    for (int k : {0, 20, 47})
        for (bool intended : {false, true}) {
            const Camera3D& cam = w.camera(k, intended);
            const Mat3& H = intended ? rec.intended[k] : rec.truth[k];
            for (int y = 3; y < 240; y += 17)
                for (int x = 3; x < 320; x += 19) {
                    const Hit h = w.cast(cam.centre, cam.ray(cv::Point2d(x, y)));
                    if (h.kind != Hit::Ground) continue;
                    EXPECT_LT(cv::norm(apply(H, cv::Point2d(h.point[0], h.point[1])) - cv::Point2d(x, y)), 1e-3);
                    ++ground;
                }
        }
    EXPECT_GT(ground, 300);
    // Shake is planted: the true and intended cameras differ by pixels.
    const CornerError e = cornerError(rec.truth[20], rec.intended[20], cv::Size(320, 240));
    EXPECT_GT(e.mean, 0.1);
    EXPECT_LT(e.max, 15.0);
}

TEST(World3D, RoofsAreNotMappedByTheGroundHomographyParallaxGrowsWithHeight) {
    const World3D& w = forwardWorld();
    const int k0 = 10, k1 = 30;
    const Camera3D &c0 = w.camera(k0), &c1 = w.camera(k1);
    const Mat3 H0 = c0.groundHomography(), H1 = c1.groundHomography();
    // Ground motion between the two frames predicted by the homographies,
    // against where a point at height z really goes.
    const Mat3 G = H1 * H0.inv();
    cv::Point2d g(-1e9, -1e9);
    for (int x = 160; x < 320 && g.x < -1e8; x += 3) {  // a ground point right of the centre
        const Hit h = w.cast(c0.centre, c0.ray(cv::Point2d(x, 150)));
        if (h.kind == Hit::Ground) g = {h.point[0], h.point[1]};
    }
    ASSERT_GT(g.x, -1e8);
    double last_static = -1, last_motion = -1;
    for (double z : {0.0, 20.0, 40.0, 80.0, 120.0}) {
        cv::Point2d p0, p1;
        ASSERT_TRUE(c0.project(cv::Vec3d(g.x, g.y, z), p0));
        ASSERT_TRUE(c1.project(cv::Vec3d(g.x, g.y, z), p1));
        const double stat = cv::norm(p0 - apply(H0, g));     // offset from the ground point below it
        const double motion = cv::norm(p1 - apply(G, p0));  // residual after ground-plane compensation
        if (z == 0) {
            EXPECT_LT(stat, 1e-6);
            EXPECT_LT(motion, 1e-6);
        } else {
            EXPECT_GT(stat, last_static);
            EXPECT_GT(motion, last_motion);
        }
        last_static = stat, last_motion = motion;
    }
    EXPECT_GT(last_motion, 3.0) << "parallax of a 120-unit roof over 20 frames, px";
    // Real roofs seen in the frame: the homography puts them elsewhere.
    int roofs = 0;
    for (int y = 2; y < 240; y += 6)
        for (int x = 2; x < 320; x += 6) {
            const Hit h = w.cast(c0.centre, c0.ray(cv::Point2d(x, y)));
            if (!h.roof || h.point[2] < 40) continue;
            EXPECT_GT(cv::norm(apply(H0, cv::Point2d(h.point[0], h.point[1])) - cv::Point2d(x, y)), 5.0);
            ++roofs;
        }
    EXPECT_GT(roofs, 10);
}

TEST(World3D, GroundTruthBoxesCoverTheMoversColour) {
    const World3D& w = forwardWorld();
    int boxes = 0, exact = 0;
    for (const Frame3D& f : forwardFrames())
        for (const ObjectBox& b : f.objects) {
            if (b.kind != ObjectKind::Vehicle || b.visibility < 0.95) continue;
            const SceneObject& o = w.objects().objects[size_t(b.id - 1)];
            ASSERT_EQ(o.id, b.id);
            // Pixels inside the box with the car's body colour (some are its windows, edges).
            const cv::Rect r = cv::Rect(int(b.box.x), int(b.box.y), int(std::ceil(b.box.width)),
                                        int(std::ceil(b.box.height))) &
                               cv::Rect(0, 0, 320, 240);
            int like = 0;
            for (int y = r.y; y < r.y + r.height; ++y)
                for (int x = r.x; x < r.x + r.width; ++x) {
                    const cv::Vec3b p = f.bgr.at<cv::Vec3b>(y, x);
                    const cv::Vec3f d = cv::Vec3f(p[0], p[1], p[2]) - o.colour;
                    if (cv::norm(d) < 40) ++like;
                }
            EXPECT_GE(like, std::max(2, int(0.1 * r.area()))) << "id " << b.id << " frame " << b.frame;
            // The rendered footprint is where the ground-plane homography puts
            // the car's corners (box edges on half pixels, and the rounded
            // corners of a turned car reach less far: within 1.5 px).
            if (b.visibility >= 0.999) {
                const Mat3 H = w.camera(b.frame).groundHomography();
                const double c = std::cos(o.heading[b.frame]), sn = std::sin(o.heading[b.frame]);
                double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
                for (int su = -1; su <= 1; su += 2)
                    for (int sv = -1; sv <= 1; sv += 2) {
                        const double u = 0.5 * su * o.length, v = 0.5 * sv * o.width;
                        const cv::Point2d q = apply(H, o.pos[b.frame] + cv::Point2d(c * u - sn * v, sn * u + c * v));
                        x0 = std::min(x0, q.x), x1 = std::max(x1, q.x), y0 = std::min(y0, q.y), y1 = std::max(y1, q.y);
                    }
                // Pixel centres at integers: the edges of the covered area are 0.5 further out.
                EXPECT_NEAR(b.box.x, x0 + 0.5, 1.5) << "id " << b.id;
                EXPECT_NEAR(b.box.y, y0 + 0.5, 1.5) << "id " << b.id;
                EXPECT_NEAR(b.box.br().x, x1 + 0.5, 1.5) << "id " << b.id;
                EXPECT_NEAR(b.box.br().y, y1 + 0.5, 1.5) << "id " << b.id;
                ++exact;
            }
            // Size in the image: 15-25 px at the nominal scale, perspective makes it 0.5-2x.
            EXPECT_GT(std::max(b.box.width, b.box.height), 5.0);
            EXPECT_LT(std::max(b.box.width, b.box.height), 60.0);
            ++boxes;
        }
    EXPECT_GT(boxes, 30);
    EXPECT_GT(exact, 20);
}

TEST(World3D, OccludedMoversHaveVisibilityBelowOne) {
    const World3D& w = forwardWorld();
    int occluded = 0;
    for (const Frame3D& f : forwardFrames())
        for (const ObjectBox& b : f.objects) {
            EXPECT_GT(b.visibility, 0.0);
            EXPECT_LE(b.visibility, 1.0);
            if (b.consider) {
                EXPECT_GE(b.visibility, 0.5);
            }
            // Well inside the frame, so that only a structure can hide part of it.
            if (b.box.x < 3 || b.box.y < 3 || b.box.br().x > 317 || b.box.br().y > 237) continue;
            if (b.visibility > 0.9) continue;
            // Hidden by a building, tree or pole (some ray into its box hits one),
            // or by another mover drawn over it.
            const Camera3D& cam = w.camera(b.frame);
            bool structure = false, mover = false;
            const auto& objs = w.objects().objects;
            for (double y = b.box.y - 2; y <= b.box.br().y + 2 && !structure && !mover; y += 0.5)
                for (double x = b.box.x - 2; x <= b.box.br().x + 2 && !structure && !mover; x += 0.5) {
                    const Hit h = w.cast(cam.centre, cam.ray(cv::Point2d(x, y)));
                    structure = structure || h.kind == Hit::Structure;
                    cv::Vec3f c;
                    const cv::Point2d gp(h.point[0], h.point[1]);
                    for (const SceneObject& o : objs)
                        mover = mover || (h.kind == Hit::Ground && o.id != b.id &&
                                          sampleObject(o, w.objects().shadow, b.frame, gp, c) == ObjectSample::Body &&
                                          sampleObject(objs[size_t(b.id - 1)], w.objects().shadow, b.frame, gp, c) ==
                                              ObjectSample::Body);
                }
            EXPECT_TRUE(structure || mover) << "id " << b.id << " frame " << b.frame << " visibility " << b.visibility;
            occluded += structure;
        }
    EXPECT_GE(occluded, 1);
}

TEST(World3D, StructureCoversAFairShareOfTheFrameAndIsListed) {
    for (const char* name : {"forward", "orbit", "low-hover"}) {
        const World3D w(aeroStill(), smallScene(name, 1));
        const Frame3D f = w.render(24, false);
        long samples = 0;
        for (const StructureBox& s : f.structures) {
            samples += s.samples;
            EXPECT_TRUE(s.cls == kClassBuilding || s.cls == kClassTree || s.cls == kClassPole);
            EXPECT_GE(s.id, 1);
            EXPECT_LE(s.id, int(w.structures().size()));
        }
        const double share = double(samples) / (4.0 * 320 * 240);
        EXPECT_GT(share, 0.15) << name;
        EXPECT_LT(share, 0.6) << name;
        EXPECT_GT(f.structures.size(), 20u) << name;
        EXPECT_FALSE(f.objects.empty()) << name;
    }
}

TEST(World3D, SameSeedSameFrames) {
    const Scene3DConfig c = smallScene("orbit", 5);
    const World3D a(aeroStill(), c), b(aeroStill(), c);
    Scene3DConfig c2 = c;
    c2.seed = 6;
    const World3D d(aeroStill(), c2);
    for (int k : {0, 31}) {
        const Frame3D fa = a.render(k), fb = b.render(k), fd = d.render(k);
        EXPECT_EQ(cv::norm(fa.bgr, fb.bgr, cv::NORM_INF), 0.0);
        EXPECT_GT(cv::norm(fa.bgr, fd.bgr, cv::NORM_L1), 0.0);
        ASSERT_EQ(fa.objects.size(), fb.objects.size());
        for (size_t i = 0; i < fa.objects.size(); ++i) EXPECT_EQ(fa.objects[i].box, fb.objects[i].box);
    }
}
