#!/usr/bin/env python3
"""The steadiest view centre a fixed crop allows on a synth clip: a reference for issue 14.

    scripts/shake_bound.py CLIP.path.csv WIDTH HEIGHT ZOOM

From the clip's true camera path (aeroeval synth --path-out: world -> frame k),
finds the view-centre path, inside the crop at ZOOM on every frame, with the
least residual shake as `aeroeval shake` measures it (RMS of the centre's
deviation from its own 31-frame moving average, output px), by projected FISTA
per axis. The rotation is corrected to its own 31-frame average (what a
stabilizer that removes rotation shake must do), and the corner room that
rotation takes is linearised: the margin on x shrinks by (H/ZOOM/2)|d angle|,
on y by (W/ZOOM/2)|d angle|. Every frame's deviation counts in the objective,
the clip's ends too (their windows shrink), as in aerostab's own refinement;
the score is over the frames `aeroeval shake` scores. The clip's zoom is fixed
(a path that zooms in where it needs room, as aerostab's does, can do
better at the same mean zoom), so this is a reference, not a strict bound.
Prints the figure with and without the rotation's corner room.
"""
import math
import sys


def inv(m):
    a, b, c, d, e, f, g, h, i = m
    A, B, C = e * i - f * h, -(d * i - f * g), d * h - e * g
    D, E, F = -(b * i - c * h), a * i - c * g, -(a * h - b * g)
    G, H, I = b * f - c * e, -(a * f - c * d), a * e - b * d
    det = a * A + b * B + c * C
    return [A / det, D / det, G / det, B / det, E / det, H / det, C / det, F / det, I / det]


def apply(m, x, y):
    w = m[6] * x + m[7] * y + m[8]
    return (m[0] * x + m[1] * y + m[2]) / w, (m[3] * x + m[4] * y + m[5]) / w


def windows(n, h):
    return [min(h, k, n - 1 - k) for k in range(n)]


def residuals(w, hk):
    c = [0.0]
    for v in w:
        c.append(c[-1] + v)
    return [w[k] - (c[k + hk[k] + 1] - c[k - hk[k]]) / (2 * hk[k] + 1) for k in range(len(w))]


def gradient(r, hk):
    n = len(r)
    spread = [0.0] * (n + 1)
    for k in range(n):
        a = 2 * r[k] / (2 * hk[k] + 1)
        spread[k - hk[k]] += a
        spread[k + hk[k] + 1] -= a
    g, run = [0.0] * n, 0.0
    for j in range(n):
        run += spread[j]
        g[j] = 2 * r[j] - run
    return g


def steadiest(p, lo, hi, h, iterations=1500):
    n, hk = len(p), windows(len(p), h)
    w = [min(hi[k], max(lo[k], p[k])) for k in range(n)]
    y, t = w[:], 1.0
    for _ in range(iterations):
        g = gradient(residuals(y, hk), hk)
        nxt = [min(hi[k], max(lo[k], y[k] - g[k] / 8.0)) for k in range(n)]
        tn = 0.5 * (1 + math.sqrt(1 + 4 * t * t))
        y = [nxt[k] + (t - 1) / tn * (nxt[k] - w[k]) for k in range(n)]
        w, t = nxt, tn
    return w


def scored_energy(w, h):
    n = len(w)
    c = [0.0]
    for v in w:
        c.append(c[-1] + v)
    ks = range(h, n - h)
    return sum((w[k] - (c[k + h + 1] - c[k - h]) / (2 * h + 1)) ** 2 for k in ks) / len(ks)


def main():
    if len(sys.argv) != 5:
        sys.exit(__doc__)
    path = sys.argv[1]
    try:
        W, H, zoom = int(sys.argv[2]), int(sys.argv[3]), float(sys.argv[4])
    except ValueError:
        sys.exit("shake_bound: WIDTH and HEIGHT must be integers and ZOOM a number")
    if W < 16 or H < 16:
        sys.exit("shake_bound: WIDTH and HEIGHT must be at least 16")
    if not zoom >= 1:
        sys.exit("shake_bound: ZOOM must be >= 1")
    try:
        with open(path) as f:
            if not f.readline().startswith("frame,true_h00"):
                sys.exit("shake_bound: %s is not a synth path CSV" % path)
            rows = []
            for n, line in enumerate(f, 2):
                if not line.strip():
                    continue
                cells = line.split(",")
                if len(cells) != 19:
                    sys.exit("shake_bound: %s line %d: expected 19 fields" % (path, n))
                rows.append(list(map(float, cells[1:10])))
    except OSError as e:
        sys.exit("shake_bound: cannot read %s: %s" % (path, e.strerror))
    except ValueError:
        sys.exit("shake_bound: %s: a field is not a number" % path)
    h = 15
    if len(rows) < 2 * h + 2:
        sys.exit("shake_bound: the clip needs at least %d frames" % (2 * h + 2))
    cx, cy = (W - 1) / 2, (H - 1) / 2
    centre, unit, angle = [], [], []
    for m in rows:
        try:
            mi = inv(m)
        except ZeroDivisionError:
            sys.exit("shake_bound: %s has a singular homography" % path)
        p, q = apply(mi, cx, cy), apply(mi, cx + 1, cy)
        centre.append(p)
        unit.append(math.hypot(q[0] - p[0], q[1] - p[1]))  # world units per frame px
        angle.append(math.atan2(q[1] - p[1], q[0] - p[0]))
    n, s0 = len(rows), sum(unit) / len(unit)
    hk = windows(n, h)
    d_angle = [abs(v) for v in residuals(angle, hk)]
    for label, rot in (("translation only", False), ("rotation corrected to its 1 s mean", True)):
        total = 0.0
        for axis, margin, other in ((0, (W - W / zoom) / 2, H / zoom / 2), (1, (H - H / zoom) / 2, W / zoom / 2)):
            p = [centre[k][axis] / s0 for k in range(n)]
            room = [max(0.0, margin - (other * d_angle[k] if rot else 0.0)) * unit[k] / s0 for k in range(n)]
            w = steadiest(p, [p[k] - room[k] for k in range(n)], [p[k] + room[k] for k in range(n)], h)
            total += scored_energy(w, h)
        print("%s: zoom %.4f, %s: residual shake %.3f px" % (path, zoom, label, zoom * math.sqrt(total)))


if __name__ == "__main__":
    main()
