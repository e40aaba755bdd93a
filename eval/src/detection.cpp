#include "aeroeval/detection.hpp"

#include "aerostab/assignment.hpp"
#include "aerostab/box_geometry.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <stdexcept>
#include <string>

namespace aeroeval {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::vector<std::vector<const MotRow*>> byFrame(const std::vector<MotRow>& rows, int frames, const char* what,
                                                bool (*keep)(const MotRow&)) {
    std::vector<std::vector<const MotRow*>> out(frames + 1);
    std::vector<std::set<int>> ids(frames + 1);
    for (const MotRow& r : rows) {
        if (r.frame < 1 || r.frame > frames)
            throw std::invalid_argument(std::string(what) + ": frame " + std::to_string(r.frame) +
                                        " is outside the sequence (1.." + std::to_string(frames) + ")");
        if (!keep(r)) continue;
        if (!ids[r.frame].insert(r.id).second)
            throw std::invalid_argument(std::string(what) + ": id " + std::to_string(r.id) + " appears twice in frame " +
                                        std::to_string(r.frame));
        out[r.frame].push_back(&r);
    }
    return out;
}

// Distance matrix 1 - IoU, NaN where the pair may not match.
std::vector<std::vector<double>> distances(const std::vector<const MotRow*>& a, const std::vector<const MotRow*>& b,
                                           double tau) {
    std::vector<std::vector<double>> d(a.size(), std::vector<double>(b.size(), kNaN));
    const double max_d = 1.0 - tau;
    for (size_t i = 0; i < a.size(); ++i)
        for (size_t j = 0; j < b.size(); ++j) {
            const double dist = 1.0 - aerostab::box_iou(a[i]->box, b[j]->box);
            if (dist <= max_d) d[i][j] = dist;
        }
    return d;
}

// The (row, column) pairs, by row, of core's minimum-cost assignment of a
// matrix whose non-finite entries forbid the pair.
std::vector<std::pair<int, int>> minCostAssignment(const std::vector<std::vector<double>>& cost) {
    const int rows = int(cost.size()), cols = rows ? int(cost[0].size()) : 0;
    std::vector<double> flat;
    flat.reserve(size_t(rows) * size_t(cols));
    for (const auto& r : cost) flat.insert(flat.end(), r.begin(), r.end());
    const std::vector<int> col_of = aerostab::solve_assignment(flat, rows, cols);
    std::vector<std::pair<int, int>> out;
    for (int i = 0; i < rows; ++i)
        if (col_of[size_t(i)] >= 0) out.emplace_back(i, col_of[size_t(i)]);
    return out;
}

}  // namespace

namespace {

// (a) The paper's per-frame one-to-one matching; `kept` gets the detections
// that count (unmatched ones matching an ignore box are dropped).
FrameDetection paperFrame(int f, const std::vector<const MotRow*>& g, const std::vector<const MotRow*>& det,
                          const std::vector<const MotRow*>& ignore, double tau, std::vector<const MotRow*>& kept,
                          std::vector<char>& g_matched) {
    FrameDetection fd;
    fd.frame = f;
    const auto pairs = minCostAssignment(distances(g, det, tau));
    g_matched.assign(g.size(), 0);
    for (const auto& p : pairs) g_matched[p.first] = 1;
    std::vector<char> det_matched(det.size(), 0);
    for (const auto& p : pairs) det_matched[p.second] = 1;
    std::vector<const MotRow*> unmatched;
    std::vector<int> unmatched_idx;
    for (size_t j = 0; j < det.size(); ++j)
        if (!det_matched[j]) {
            unmatched.push_back(det[j]);
            unmatched_idx.push_back(int(j));
        }
    std::vector<char> dropped(det.size(), 0);
    if (!ignore.empty() && !unmatched.empty())
        for (const auto& p : minCostAssignment(distances(ignore, unmatched, tau))) {
            dropped[unmatched_idx[p.second]] = 1;
            ++fd.ignored;
        }
    kept.clear();
    for (size_t j = 0; j < det.size(); ++j)
        if (!dropped[j]) kept.push_back(det[j]);
    fd.gt = int(g.size());
    fd.detections = int(kept.size());
    fd.tp = int(pairs.size());
    fd.fn = fd.gt - fd.tp;
    fd.fp = fd.detections - fd.tp;
    return fd;
}

// (b) CLEAR-MOT, py-motmetrics' MOTAccumulator.update.
struct ClearMot {
    std::map<int, int> last;  // object id -> last matched track id
    double dist_sum = 0;

    void update(const std::vector<const MotRow*>& g, const std::vector<const MotRow*>& d, double tau,
                DetectionSummary& s) {
        auto dist = distances(g, d, tau);
        std::vector<char> om(g.size(), 0), hm(d.size(), 0);
        if (!g.empty() && !d.empty()) {
            keepLastPairs(g, d, dist, om, hm, s);
            for (size_t i = 0; i < g.size(); ++i)
                for (size_t j = 0; j < d.size(); ++j)
                    if (om[i] || hm[j]) dist[i][j] = kNaN;
            for (const auto& p : minCostAssignment(dist)) {
                const int o = g[p.first]->id, h = d[p.second]->id;
                auto it = last.find(o);
                if (it != last.end() && it->second != h)
                    ++s.switches;
                else
                    ++s.matches;
                dist_sum += dist[p.first][p.second];
                om[p.first] = hm[p.second] = 1;
                last[o] = h;
            }
        }
        for (char x : om) s.mot_fn += !x;
        for (char x : hm) s.mot_fp += !x;
    }

    // Objects still within the gate of the track they matched last keep it.
    void keepLastPairs(const std::vector<const MotRow*>& g, const std::vector<const MotRow*>& d,
                       const std::vector<std::vector<double>>& dist, std::vector<char>& om, std::vector<char>& hm,
                       DetectionSummary& s) {
        for (size_t i = 0; i < g.size(); ++i) {
            auto it = last.find(g[i]->id);
            if (it == last.end()) continue;
            for (size_t j = 0; j < d.size(); ++j) {
                if (hm[j] || d[j]->id != it->second) continue;
                if (std::isfinite(dist[i][j])) {
                    om[i] = hm[j] = 1;
                    ++s.matches;
                    dist_sum += dist[i][j];
                }
                break;
            }
        }
    }
};

// Identity counts, then the global id assignment maximising IDTP.
struct IdentityCounts {
    std::map<int, int> ocs, hcs;
    std::map<std::pair<int, int>, int> tps;

    void add(const std::vector<const MotRow*>& g, const std::vector<const MotRow*>& d, double tau) {
        for (const MotRow* r : g) ++ocs[r->id];
        for (const MotRow* r : d) ++hcs[r->id];
        const auto full = distances(g, d, tau);
        for (size_t i = 0; i < g.size(); ++i)
            for (size_t j = 0; j < d.size(); ++j)
                if (std::isfinite(full[i][j])) ++tps[{g[i]->id, d[j]->id}];
    }

    void score(DetectionSummary& s) {
        std::vector<int> oid, hid;
        std::map<int, int> oi, hi;
        for (const auto& [o, c] : ocs) {
            oi[o] = int(oid.size());
            oid.push_back(o);
        }
        for (const auto& [h, c] : hcs) {
            hi[h] = int(hid.size());
            hid.push_back(h);
        }
        if (!oid.empty() && !hid.empty()) {
            std::vector<std::vector<double>> cost(oid.size(), std::vector<double>(hid.size(), kNaN));
            for (const auto& [k, c] : tps) cost[oi[k.first]][hi[k.second]] = -double(c);
            for (const auto& p : minCostAssignment(cost)) s.idtp += tps[{oid[p.first], hid[p.second]}];
        }
        s.idfn = s.gt_boxes - s.idtp;
        s.idfp = s.detections - s.idtp;
        s.idf1 = s.gt_boxes + s.detections > 0 ? 2.0 * s.idtp / (s.gt_boxes + s.detections) : 0.0;
        s.idp = s.detections > 0 ? double(s.idtp) / s.detections : 0.0;
        s.idr = s.gt_boxes > 0 ? double(s.idtp) / s.gt_boxes : 0.0;
    }
};

}  // namespace

DetectionSummary evaluateDetections(const std::vector<MotRow>& gt, const std::vector<MotRow>& tracks, int frames,
                                    double tau) {
    if (!(tau > 0.0 && tau <= 1.0)) throw std::invalid_argument("IoU threshold must be in (0, 1]");
    if (frames < 1) throw std::invalid_argument("the sequence has no frames");
    DetectionSummary s;
    s.iou = tau;
    s.frames = frames;
    const auto G = byFrame(gt, frames, "ground truth", [](const MotRow& r) { return r.consider(); });
    const auto I = byFrame(gt, frames, "ground truth", [](const MotRow& r) { return !r.consider(); });
    const auto D = byFrame(tracks, frames, "tracks", [](const MotRow&) { return true; });

    std::map<int, ObjectRecall> objects;
    ClearMot mot;
    IdentityCounts ids;
    std::vector<const MotRow*> d;
    std::vector<char> g_matched;
    for (int f = 1; f <= frames; ++f) {
        const auto& g = G[f];
        const FrameDetection fd = paperFrame(f, g, D[f], I[f], tau, d, g_matched);
        s.per_frame.push_back(fd);
        s.gt_boxes += fd.gt;
        s.detections += fd.detections;
        s.ignored += fd.ignored;
        s.tp += fd.tp;
        s.fp += fd.fp;
        s.fn += fd.fn;
        for (size_t i = 0; i < g.size(); ++i) {
            ObjectRecall& o = objects[g[i]->id];
            if (o.boxes == 0) o.id = g[i]->id, o.cls = g[i]->cls;
            ++o.boxes;
            o.matched += g_matched[i];
            o.mean_w += g[i]->box.width, o.mean_h += g[i]->box.height;
        }
        mot.update(g, d, tau, s);
        ids.add(g, d, tau);
    }
    s.gt_objects = int(objects.size());
    for (auto& [id, o] : objects) {
        o.mean_w /= o.boxes, o.mean_h /= o.boxes;
        s.objects.push_back(o);
    }
    s.dr = s.tp + s.fn > 0 ? double(s.tp) / (s.tp + s.fn) : 0.0;
    s.far = s.tp + s.fp > 0 ? double(s.fp) / (s.tp + s.fp) : 0.0;
    s.fp_per_frame = double(s.fp) / frames;
    s.mota = s.gt_boxes > 0 ? 1.0 - double(s.mot_fn + s.mot_fp + s.switches) / s.gt_boxes : 0.0;
    s.motp = s.matches + s.switches > 0 ? 1.0 - mot.dist_sum / (s.matches + s.switches) : 0.0;
    ids.score(s);
    return s;
}

void setGroundSpeeds(DetectionSummary& s, const std::vector<MotRow>& gt, const std::vector<Mat3>& world_to_frame) {
    const int n = int(world_to_frame.size());
    // Frame k+1's pixels carried back into frame k through the world, once per frame.
    std::vector<Mat3> back(size_t(std::max(n - 1, 0)));
    for (int k = 0; k + 1 < n; ++k) back[size_t(k)] = world_to_frame[size_t(k)] * world_to_frame[size_t(k + 1)].inv();
    std::map<int, std::map<int, cv::Point2d>> centres;  // id -> frame -> box centre
    for (const MotRow& r : gt)
        if (r.consider() && r.frame >= 1 && r.frame <= n)
            centres[r.id][r.frame] = {r.box.x + 0.5 * r.box.width, r.box.y + 0.5 * r.box.height};
    for (ObjectRecall& o : s.objects) {
        std::vector<double> v;
        const auto it = centres.find(o.id);
        if (it == centres.end()) continue;
        for (const auto& [f, c] : it->second) {
            const auto next = it->second.find(f + 1);
            if (next == it->second.end()) continue;
            const cv::Point2d b = apply(back[size_t(f - 1)], next->second);
            v.push_back(std::hypot(b.x - c.x, b.y - c.y));
        }
        if (v.empty()) continue;
        std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
        o.speed = v[v.size() / 2];
    }
}

namespace {

// Objects into bins by `key`: bins[i] holds keys in [edges[i], edges[i + 1]).
std::vector<RecallBin> binned(const DetectionSummary& s, const std::vector<double>& edges,
                              const std::vector<std::string>& names, double (*key)(const ObjectRecall&)) {
    std::vector<RecallBin> bins(names.size());
    for (size_t i = 0; i < bins.size(); ++i) bins[i].name = names[i];
    for (const ObjectRecall& o : s.objects) {
        const double k = key(o);
        if (std::isnan(k)) continue;
        for (size_t i = 0; i + 1 < edges.size(); ++i)
            if (k >= edges[i] && k < edges[i + 1]) {
                ++bins[i].objects, bins[i].boxes += o.boxes, bins[i].matched += o.matched;
                break;
            }
    }
    std::vector<RecallBin> out;
    for (RecallBin& b : bins)
        if (b.boxes > 0) {
            b.dr = double(b.matched) / b.boxes;
            out.push_back(b);
        }
    return out;
}

constexpr double kInf = std::numeric_limits<double>::infinity();

}  // namespace

std::vector<RecallBin> recallByClass(const DetectionSummary& s) {
    // MOTChallenge classes: 1 pedestrian, 3 car (aeroeval synth writes these).
    return binned(s, {0, 1, 2, 3}, {"person", "vehicle", "other"}, [](const ObjectRecall& o) {
        return o.cls == 1 ? 0.5 : o.cls == 3 ? 1.5 : 2.5;
    });
}

std::vector<RecallBin> recallBySize(const DetectionSummary& s) {
    return binned(s, {0, 8, 16, 32, kInf}, {"< 8 px", "8-16 px", "16-32 px", ">= 32 px"},
                  [](const ObjectRecall& o) { return std::max(o.mean_w, o.mean_h); });
}

std::vector<RecallBin> recallBySpeed(const DetectionSummary& s) {
    return binned(s, {0, 0.5, 1, 2, kInf}, {"< 0.5 px/frame", "0.5-1 px/frame", "1-2 px/frame", ">= 2 px/frame"},
                  [](const ObjectRecall& o) { return o.speed; });
}

FalseTrackSummary countFalseTracks(const std::vector<MotRow>& gt, const std::vector<MotRow>& tracks,
                                   const std::vector<MotRow>* structure, int frames, double iou, double overlap) {
    FalseTrackSummary out;
    out.frames = frames;
    auto index = [frames](const std::vector<MotRow>& rows) {
        std::vector<std::vector<const MotRow*>> by(size_t(std::max(frames, 0)) + 1);
        for (const MotRow& r : rows)
            if (r.frame >= 1 && r.frame <= frames) by[size_t(r.frame)].push_back(&r);
        return by;
    };
    const auto g = index(gt);
    const auto st = structure ? index(*structure) : std::vector<std::vector<const MotRow*>>();
    struct Count {
        int frames = 0, unmatched = 0, on_structure = 0;
    };
    std::map<int, Count> per_id;
    for (const MotRow& t : tracks) {
        if (t.frame < 1 || t.frame > frames) continue;
        Count& c = per_id[t.id];
        ++c.frames;
        bool matched = false;
        for (const MotRow* q : g[size_t(t.frame)]) matched = matched || aerostab::box_iou(t.box, q->box) >= iou;
        if (!matched) ++c.unmatched;
        if (structure && t.box.area() > 0) {
            double best = 0;
            for (const MotRow* q : st[size_t(t.frame)]) best = std::max(best, (t.box & q->box).area() / t.box.area());
            if (best >= overlap) ++c.on_structure;
        }
    }
    out.tracks = int(per_id.size());
    for (const auto& [id, c] : per_id) {
        if (2 * c.unmatched <= c.frames) continue;
        ++out.false_tracks;
        out.false_ids.push_back(id);
        if (2 * c.on_structure > c.frames) ++out.false_on_structure;
    }
    if (frames > 0) {
        out.per_100_frames = 100.0 * out.false_tracks / frames;
        out.structure_per_100_frames = 100.0 * out.false_on_structure / frames;
    }
    return out;
}

}  // namespace aeroeval

