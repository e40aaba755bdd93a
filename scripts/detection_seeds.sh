#!/usr/bin/env bash
# Moving-object detection on the GoogleTest clips (tests/detection_fixture.hpp:
# 480x360, 120 frames, shaky pan, 4 vehicles, 4 people, 3 parked), seeds
# 1-16: DR, FAR and how many objects in view >= 2 s got one track for >= 80 %
# of that time, per clip and in all. A survey: asserts nothing.
#   scripts/detection_seeds.sh [BUILD_DIR]
set -euo pipefail
BUILD=${1:-build}
cd "$(dirname "$0")/.."
[ -x "$BUILD/tests/detection_tests" ] || { echo "detection_seeds: no $BUILD/tests/detection_tests (build first: make build)" >&2; exit 1; }
"$BUILD/tests/detection_tests" --gtest_also_run_disabled_tests --gtest_filter='DISABLED_Seeds/*' 2>&1 |
  grep -E '\[ figures  \] (survey|  object)' | sed 's/^\[ figures  \] //' | python3 -c '
import re, sys
tp = fn = fp = cov = lon = 0
met = n = 0
for line in sys.stdin:
    line = line.rstrip()
    m = re.search(r"survey seed (\d+) (\w+): DR ([\d.]+) .*FAR ([\d.]+) +TP (\d+) FN (\d+) FP (\d+).*coverage >= 80%: (\d+)/(\d+)", line)
    if not m:
        print("    " + line.strip())
        continue
    seed, world, dr, far, a, b, c, d, e = m.groups()
    tp += int(a); fn += int(b); fp += int(c); cov += int(d); lon += int(e); n += 1
    ok = float(dr) >= 0.85 and float(far) <= 0.2 and d == e
    met += ok
    print("seed %2s %-6s DR %s FAR %s  one track >= 80%%: %s/%s%s" % (seed, world, dr, far, d, e, "" if ok else "  <-"))
if n == 0:
    sys.exit("detection_seeds: the survey printed no figures")
print("all: DR %.3f FAR %.3f, one track >= 80%%: %d/%d objects; %d of %d clips meet DR >= 0.85, FAR <= 0.2 and full coverage"
      % (tp / (tp + fn), fp / (tp + fp), cov, lon, met, n))
'
