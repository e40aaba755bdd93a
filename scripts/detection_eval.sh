#!/usr/bin/env bash
# Moving-object detection on the `aeroeval synth --scene` clips (the set
# docs/moving_objects.md reports): hover, hover + 1 large vehicle, pan,
# handheld and static-movers, and the scenes with depth (parallax) forward,
# orbit and low-hover, seeds 1-3, 640x480, 200 frames. Prints DR, FAR and
# IDF1 per clip (aeroeval metrics, IoU >= 0.2), false tracks per 100 frames
# (track ids matching no GT box in more than half of their frames; "on
# structure": those lying mostly on buildings, trees or poles, depth scenes
# only) and the number of clips meeting the bar (DR >= 0.85, FAR <= 0.2).
# A benchmark: asserts nothing.
#   scripts/detection_eval.sh [BUILD_DIR] [CLIP_CACHE_DIR] [-p key=value ...]
# Clips are made once into CLIP_CACHE_DIR (default: a temporary directory);
# the -p options go to aerohost (compare a parameter against the defaults).
# SCENES="forward orbit low-hover" runs those scenes only (a quicker check;
# the depth scenes' figures move by +-0.05 a clip with any small change, so
# decide on the means over all of them).
set -euo pipefail
BUILD=${1:-build}
CACHE=${2:-}
shift $(( $# > 2 ? 2 : $# ))
cd "$(dirname "$0")/.."
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
[ -n "$CACHE" ] || CACHE="$T/clips"
mkdir -p "$CACHE"
EVAL="$BUILD/eval/aeroeval"
HOST="$BUILD/host/aerohost -f $BUILD/aerostab.so -q"
for f in "$EVAL" "$BUILD/host/aerohost" "$BUILD/aerostab.so"; do
  [ -e "$f" ] || { echo "detection_eval: no $f (build first: make build)" >&2; exit 1; }
done
[ -r samples/aero1.jpg ] || { echo "detection_eval: samples/aero1.jpg is missing" >&2; exit 1; }

all_scenes="handheld hover hoverL pan static-movers forward orbit low-hover"
clips=()
for scene in ${SCENES:-$all_scenes}; do
  case " $all_scenes " in *" $scene "*) ;; *) echo "detection_eval: unknown scene '$scene' in SCENES (one of: $all_scenes)" >&2; exit 2 ;; esac
  for seed in 1 2 3; do clips+=("${scene}_s$seed"); done
done
[ ${#clips[@]} -gt 0 ] || { echo "detection_eval: SCENES names no scene (one of: $all_scenes)" >&2; exit 2; }

make_clip() {  # name
  local name=$1 scene=${1%_s*} seed=${1##*_s} extra=()
  [ "$scene" = hoverL ] && { scene=hover; extra=(--large 1); }
  case $scene in forward | orbit | low-hover) extra=(--structure-out "$CACHE/$name.structure.txt") ;; esac
  [ -s "$CACHE/$name.mp4" ] && [ -s "$CACHE/$name.gt.txt" ] && [ -s "$CACHE/$name.path.csv" ] && return 0
  "$EVAL" synth --image samples/aero1.jpg -o "$CACHE/$name.mp4" --scene "$scene" "${extra[@]}" \
    --size 640x480 --frames 200 --seed "$seed" --gt-out "$CACHE/$name.gt.txt" --path-out "$CACHE/$name.path.csv" \
    >"$T/$name.synth.txt" 2>&1 ||
    { echo "detection_eval: aeroeval synth failed on $name:" >&2; tail -3 "$T/$name.synth.txt" >&2; exit 1; }
}

run_clip() {  # name -> "DR FAR IDF1 FALSE_PER_100 STRUCTURE_PER_100" (the last "-" without structure boxes)
  local name=$1 st=()
  shift
  [ -s "$CACHE/$name.structure.txt" ] && st=(--structure "$CACHE/$name.structure.txt")
  $HOST "$CACHE/$name.mp4" --pass 1 --log "$T/$name.log" --tracks "$T/$name.t.txt" "$@" >"$T/$name.host.txt" 2>&1 ||
    { echo "detection_eval: aerohost failed on $name: $(tail -1 "$T/$name.host.txt")" >&2; return 1; }
  "$EVAL" metrics "$CACHE/$name.mp4" --tracks "$T/$name.t.txt" --gt "$CACHE/$name.gt.txt" "${st[@]}" \
    --gt-path "$CACHE/$name.path.csv" \
    --no-shake --json "$T/$name.json" >/dev/null 2>&1
  python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); d=d.get("detection",d); s=d.get("false_tracks_structure_per_100_frames"); print("%.3f %.3f %.3f %.2f %s"%(d["dr"],d["far"],d["idf1"],d["false_tracks_per_100_frames"],"-" if s is None else "%.2f"%s))' "$T/$name.json"
}

for c in "${clips[@]}"; do make_clip "$c"; done
# Two clips at a time (pass 1 uses two threads, but waits on matching).
for c in "${clips[@]}"; do
  ( run_clip "$c" "$@" >"$T/$c.res" ) &
  while [ "$(jobs -rp | wc -l)" -ge 2 ]; do wait -n; done
done
wait
for c in "${clips[@]}"; do
  [ -s "$T/$c.res" ] || { echo "detection_eval: no figures for $c (see the message above)" >&2; exit 1; }
done

echo "| clip | DR | FAR | IDF1 | false tracks /100 fr | on structure /100 fr |"
echo "|---|---|---|---|---|---|"
met=0
for c in "${clips[@]}"; do
  read -r dr far idf1 ft fts <"$T/$c.res"
  echo "| $c | $dr | $far | $idf1 | $ft | $fts |"
  awk -v d="$dr" -v f="$far" 'BEGIN{exit !(d>=0.85 && f<=0.2)}' && met=$((met + 1))
done
cat "$T"/*.res | awk -v met=$met -v n=${#clips[@]} '{d+=$1; f+=$2; i+=$3; t+=$4} END{printf "mean DR %.3f FAR %.3f IDF1 %.3f, false tracks %.2f per 100 frames; bar (DR >= 0.85, FAR <= 0.2) met on %d of %d clips\n", d/NR, f/NR, i/NR, t/NR, met, n}'
# Where the misses are: DR per scene by speed over the ground and by size
# (aeroeval metrics' dr_by_speed / dr_by_size, boxes summed over the seeds).
python3 - "$T" "${clips[@]}" <<'PY'
import collections, json, sys
t, clips = sys.argv[1], sys.argv[2:]
for key, what in (("dr_by_speed", "speed over the ground"), ("dr_by_size", "size (larger side)")):
    acc, names = collections.defaultdict(lambda: collections.defaultdict(lambda: [0, 0])), []
    for c in clips:
        d = json.load(open(f"{t}/{c}.json"))
        for b in d.get("detection", d).get(key, []):
            if b["bin"] not in names: names.append(b["bin"])
            a = acc[c.rsplit("_s", 1)[0]][b["bin"]]
            a[0] += b["matched"]; a[1] += b["boxes"]
    if not acc: continue
    print(f"\nDR by {what} (boxes)\n\n| scene | " + " | ".join(names) + " |\n|---|" + "---|" * len(names))
    for scene, bins in acc.items():
        print(f"| {scene} | " + " | ".join("%.3f (%d)" % (bins[n][0] / bins[n][1], bins[n][1]) if bins[n][1] else "-" for n in names) + " |")
PY
